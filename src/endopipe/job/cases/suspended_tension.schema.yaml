# cases.<model>.tension of endopipe.job.cases.suspended_tension (JSON Schema draft 2020-12), per model.
# Each model's case object also has the keys of common.schema.yaml; a key given here too is merged
# over that one (endopipe.job.cases.schema).
suspended:
  description: 'Micropipette tension (Section 2.2.2): bond by pressing, pull back to zero force (L0), stretch.'
  properties:
    bond_compression:
      description: 'Pipette bonding step: compression of the cell between the bonded pipette faces, fraction of the diameter (1); the paper: about 0.2.'
      type: number
      default: 0.2
      exclusiveMinimum: 0
      exclusiveMaximum: 1
    bond_increments:
      description: Increments of the bonding step (1).
      type: integer
      default: 8
      minimum: 1
      maximum: 10000
    pullback_step:
      description: Pull-back is done in steps of this fraction of the diameter until the pipette force turns tensile; L0 is the gap at zero force, interpolated (1).
      type: number
      default: 0.05
      exclusiveMinimum: 0
      exclusiveMaximum: 1
    pullback_increments:
      description: Increments of each pull-back step (1).
      type: integer
      default: 4
      minimum: 1
      maximum: 10000
    max_pullback_steps:
      description: Pull-back steps tried before giving up (1).
      type: integer
      default: 10
      minimum: 1
      maximum: 1000
    elongation:
      description: 'Final elongation of the reference length L0 (1); the paper: 0.5.'
      type: number
      default: 0.5
      exclusiveMinimum: 0
      exclusiveMaximum: 10
