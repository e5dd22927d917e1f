# cases.<model>.compression of endopipe.job.cases.slab_compression (JSON Schema draft 2020-12), per model.
# Each model's case object also has the keys of common.schema.yaml; a key given here too is merged
# over that one (endopipe.job.cases.schema).
flat:
  description: Top and bottom compressed symmetrically by frictionless rigid plates (Section 2.4.1).
  properties:
    compression:
      description: 'Final compression: plate travel as a fraction of the undeformed height (1); the paper: 0.5.'
      type: number
      default: 0.5
      exclusiveMinimum: 0
      exclusiveMaximum: 1
    plates:
      description: 'How the plates load the faces.  bonded_bottom = prescribed face displacements (the paper''s method) with the bottom bonded to the substrate as in shear: the top plate rests on the top face from the start (prestress included), every top node following it in z and sliding freely in x and y (the plate may pull; the pulling force is reported); sliding = the same with the bottom face sliding too (held in z only; the in-plane rigid modes by a determinate set), the literal reading of "vertical displacements"; contact = the free slab is prestressed alone (it wrinkles under the AF prestrain), then two plates press it by unilateral frictionless contact (slow, and it fails before 50% at the paper''s density).'
      type: string
      enum: [bonded_bottom, sliding, contact]
      default: bonded_bottom
    compression_from_biaxial:
      description: 'true = compress to the thickness strain the biaxial case''s in-plane stretch gives an incompressible solid, 1 - 1 / ((1 + stretch_x)(1 + stretch_y)) with cases.flat.biaxial.stretch_x and stretch_y (7% equibiaxial: 0.1266), instead of compression: the paper''s "compression (in radial direction) represents an approximate equivalent of biaxial tension" (Discussion); the study compression_as_stretch. false = compression.'
      type: boolean
      default: false
