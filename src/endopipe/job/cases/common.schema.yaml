# The keys every load case has, cases.<model>.<case>.<key> (JSON Schema draft 2020-12).
# A case's own fragment (<module>.schema.yaml) may give any of them other values; a key it
# changes is merged over this one (endopipe.job.cases.schema).
enabled:
  description: Run this load case (bool).
  type: boolean
  default: true
variants:
  description: 'Cytoskeleton knockout variants to run (paper Section 3.6): hybrid = everything, no_AF = no AFs or ABs, no_MT, no_IF, no_CSK = continuum and membrane only.'
  type: array
  items:
    type: string
    enum: [hybrid, no_AF, no_MT, no_IF, no_CSK]
  uniqueItems: true
  minItems: 1
  default: [hybrid, no_AF, no_MT, no_IF, no_CSK]
prestress_increments:
  description: Increments of the prestress step (AF/AB prestrain ramped in with zero load) (1).
  type: integer
  default: 4
  minimum: 1
  maximum: 1000
n_increments:
  description: Initial number of increments of the loading step; the step size then adapts (cut back on failure, grown after easy increments) (1).
  type: integer
  default: 20
  minimum: 1
  maximum: 10000
solver:
  description: 'Solver settings for this case alone, merged over the top-level `solver` section (its keys, none required; e.g. {correction_estimate: true}); {} (default) = the solver section as it is. Every part of the job reads the merged settings: its prestress, its load steps, its model (truss_slack_smoothing_strain).'
  type: object
  default: {}
