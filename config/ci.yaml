# endopipe CI configuration: all four models on coarse meshes, to check the pipeline end to end
# quickly (not to reproduce the paper's numbers).  Keys not given take the schema defaults
# (the paper's values, as in config/config.yaml).

models: [suspended, adherent, flat, dome]

mesh:
  size_factor: 2.5   # element sizes 2.5x the default
                     # (gap_elements becomes max(1, 2 / 2.5) = 1 across the slab gaps)
