# cases.<model>.compression of endopipe.job.cases.adherent_compression (JSON Schema draft 2020-12), per model.
# Each model's case object also has the keys of common.schema.yaml; a key given here too is merged
# over that one (endopipe.job.cases.schema).
adherent:
  description: Base fixed to the substrate, frictionless rigid plate pressed on the top (Section 2.3.1).
  properties:
    compression:
      description: 'Final compression: plate travel as a fraction of the undeformed height (1); the paper: 0.5.'
      type: number
      default: 0.5
      exclusiveMinimum: 0
      exclusiveMaximum: 1
