# endopipe CI configuration: all four models on coarse meshes, to check the pipeline end to end
# quickly (not to reproduce the paper's numbers).  Keys not given take the schema defaults
# (the paper's values, as in config/config.yaml).

models: [suspended, adherent, flat, dome]

mesh:
  size_factor: 2.5   # element sizes 2.5x the default
                     # (gap_elements becomes max(1, 2 / 2.5) = 1 across the slab gaps)

cases:
  flat:
    compression:
      # The coarse CI slab (one element across the 0.05 um gaps above and below the nucleus)
      # inverts elements in those gaps somewhere between 30% and 46% compression, depending on
      # the variant; 25% keeps the CI check of this case going.  The paper's 50% is for the
      # default mesh (config/config.yaml).
      compression: 0.25
