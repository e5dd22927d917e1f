# endopipe default configuration: the paper's models (every key explicit).
# Units: um, pN, Pa (1 Pa = 1 pN/um^2).  Every key is documented in config/README.md and
# checked against workflow/schemas/config.schema.yaml.  Write large numbers as 1.2e+9 or
# 1.2e9 (both are read as numbers).

models: [suspended, adherent, flat, dome]

geometry:
  suspended:                       # Section 2.2
    cell_diameter_um: 7.4
    nucleus_diameter_um: 3.0
  adherent:                        # Section 2.3, Figure 4
    base_diameter_um: 20.0
    height_um: 8.0
    nucleus_horizontal_axis_um: 8.0
    nucleus_height_um: 4.0
    nucleus_center_height_um: 4.0  # half the cell height
  flat:                            # Section 2.4
    edge_um: 12.5
    thickness_um: 0.5
    nucleus_horizontal_axis_um: 9.0
    nucleus_height_um: 0.4
    nucleus_bottom_gap_um: 0.05
  dome:                            # Section 2.4: "height increased by 20% in the central region"
    height_increase: 0.2
    dome_radius_um: 9.0            # our choice (no profile in the paper)
    profile: cosine_squared        # top = t (1 + delta cos^2(pi r / 2R)) for r < R

materials:                         # Tables 1 and 2
  cytoplasm:
    shear_modulus_Pa: 170.0
    bulk_modulus_Pa: 2770.0
  nucleus:
    shear_modulus_Pa: 1700.0
    bulk_modulus_Pa: 27770.0
  membrane:
    shear_modulus_Pa: 3.3e+5
    thickness_um: 0.01
  cortex:
    shear_modulus_Pa: 670.0
    thickness_um: 0.2
  microtubule:
    youngs_modulus_Pa: 1.2e+9
    poisson_ratio: 0.3
    outer_diameter_um: 0.025
    inner_diameter_um: 0.017
  actin_filament:
    youngs_modulus_Pa: 2.2e+9
    diameter_um: 0.0045
    prestrain: -0.24
  intermediate_filament:
    youngs_modulus_Pa: 2.0e+9
    diameter_um: 0.010
    prestrain: 0.20
  actin_bundle:
    youngs_modulus_Pa: 3.4e+5
    diameter_um: 0.25
    prestrain: -0.24

# ---- mesh (keys of the mesher) ----
mesh:
  order: 2
  seed: 0
  size_factor: 1.0

# ---- topology (keys of the cytoskeleton generator) ----
topology:
  af_nucleus_clearance_um: 0.0
