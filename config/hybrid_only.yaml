# Overlay: only the hybrid variant of every load case (a quick look at the paper's main
# numbers).  Use on top of another config:
#   snakemake runs -j2 --configfile config/config.yaml config/hybrid_only.yaml
cases:
  suspended:
    compression: {variants: [hybrid]}
    tension: {variants: [hybrid]}
  adherent:
    compression: {variants: [hybrid]}
  flat:
    compression: {variants: [hybrid]}
    shear: {variants: [hybrid]}
  dome:
    shear: {variants: [hybrid]}
