# cases.<model>.biaxial of endopipe.job.cases.biaxial (JSON Schema draft 2020-12), per model.
# Each model's case object also has the keys of common.schema.yaml; a key given here too is merged
# over that one (endopipe.job.cases.schema).
flat: &slab_biaxial  # the dome has the same keys
  description: 'Bottom face bonded to a substrate stretched in plane, top free (paper, Discussion: "compression (in radial direction) represents an approximate equivalent of biaxial tension ... biaxial tension (in circumferential and axial directions) should be preferred in the future, corresponding to the real load of the endothelial cells in the arterial wall"). Bottom bonded (fixed) through the prestress, then every bottom node goes to u = (stretch_x (X - Xc), stretch_y (Y - Yc), 0), (Xc, Yc) the centre of the bottom face.'
  properties:
    n_increments:
      description: Initial number of increments of the stretch step; the step size then adapts (cut back on failure, grown after easy increments) (1).
      default: 5
    stretch_x: &stretch
      description: 'Engineering strain of the substrate in x (1): u_x = stretch_x (X - Xc) at the bottom face. Default 0.07: Meza et al., Cell. Mol. Bioeng. 12 (2019) 311-325, used 7% cyclic tensile strain with 1 Pa shear stress as the conditions of a healthy coronary artery, and 3-5% as those near a stenosis.'
      type: number
      default: 0.07
      exclusiveMinimum: -1
      maximum: 0.5
      x-bound-reason: 'a stretch of -100% or less folds the substrate onto its centre; above 50% is beyond the arterial wall''s physiological range (Meza et al. 2019: 3-7%) and the coarse slab meshes'
    stretch_y:
      <<: *stretch
      description: 'Engineering strain of the substrate in y (1): u_y = stretch_y (Y - Yc); any ratio to stretch_x (0 = uniaxial in x). Default 0.07 (equibiaxial, Meza et al., Cell. Mol. Bioeng. 12 (2019) 311-325: 7% cyclic strain in a healthy coronary artery, 3-5% near a stenosis).'
dome: *slab_biaxial
