# cases.<model>.shear of endopipe.job.cases.slab_shear (JSON Schema draft 2020-12), per model.
# Each model's case object also has the keys of common.schema.yaml; a key given here too is merged
# over that one (endopipe.job.cases.schema).
flat:
  description: Bottom fixed, top face displaced in x, then the same load as forces (Sections 2.4.1, 3.5).
  properties:
    variants:
      default: [hybrid]
    top_displacement_fraction:
      description: 'Prescribed x displacement of every top-face node, fraction of the undeformed thickness (1), moved as top_face says; the paper: 0.15. Its reactions are then applied as forces (force control).'
      type: number
      default: 0.15
      exclusiveMinimum: 0
      exclusiveMaximum: 10
    top_face:
      description: 'How the top face is moved (Section 2.4.1: "the cell was loaded in all the surface nodes on the top side by prescribed displacements reaching 15% of the cell height in x-direction. The resulting reaction forces were then applied in a new simulation"; Section 3.5: "The same results were obtained with the corresponding force-controlled load"). x_increment = every top node moves by fraction x thickness in x from where the prestress left it, y and z free (only x is prescribed, so the x reactions as forces give the same state exactly); rigid_increment = the top face translates rigidly by (fraction x thickness, 0, 0) from its prestressed position, as a plate bonded to it (the displacement read as a vector in x; all three reaction components are then applied as forces); x_total = every top node''s total x displacement from the undeformed mesh is fraction x thickness, y and z free (a total-displacement command after the prestress step: the shear step then also undoes, in x only, the prestress''s in-plane contraction of the top face).'
      type: string
      enum: [x_increment, rigid_increment, x_total]
      default: x_increment
dome:
  description: The flat model's shear force (hybrid) as a uniform traction on the top face (Section 3.5).
  properties:
    variants:
      default: [hybrid]
