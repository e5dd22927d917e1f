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
    wrinkling: true              # tension-field membrane: no compressive stress (it wrinkles)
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
  curvature_elements: 12           # nucleus surface size <= 2 pi R_curv / 12 (sphere, cap)
  suspended:                       # ~8.7k quadratic tetrahedra (paper: 5k-18k)
    cell_size_um: 0.5
    nucleus_size_um: 0.4
  adherent:                        # ~9.3k tetrahedra
    cell_size_um: 1.0
    nucleus_size_um: 0.8
  slab:                            # flat and dome, meshed in z_s = z_stretch z; ~6k tetrahedra
    cell_size_um: 2.0              # in-plane; through the thickness 2.0 / 20 = 0.1 um
    nucleus_size_um: 1.2
    z_stretch: 20
    gap_elements: 2                # elements across the 0.05 um gaps above/below the nucleus

# ---- topology (keys of the cytoskeleton generator) ----
topology:                          # Section 2; our choices are marked, see config/README.md
  af_nucleus_clearance_um: 0.0     # 0: leave out only FA pairs whose segment enters the nucleus
  af_pairs: all_pairs              # every FA pair clearing the nucleus (paper's text); 60 AFs, paper 36
  sphere_fa_latitude_deg: 26.565051177077986   # atan(1/2): square side faces, even FA spacing
  adherent_fa_height_fraction: 0.2 # FA ring 1.6 um above the substrate, at the periphery
  adherent_fa_azimuth_offset_deg: 15.0   # FA mirror pairs across yz: bundles along x
  ab_max_angle_to_x_deg: 10.0      # "longitudinal" bundles
  centrosome_offset_um: 0.5        # gap to the nucleus surface, horizontal
  centrosome_azimuth_deg: 30.0     # between two FA azimuths
  mt_elements_per_filament: 8
  mt_turn_fraction: 0.75
  mt_min_sagitta_ratio: 0.05       # MTs initially curved
  mt_nucleus_clearance_um: 0.05
  if_per_fa: 2                     # paper: at least two (24 in all)
  if_circle_phase_deg: 45.0
  if_min_anchor_spacing_um: 0.2

# ---- load cases (paper Sections 2.2-2.4); every case starts with the prestress step ----
cases:
  suspended:
    compression:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 20
      compression: 0.5             # plate travel / diameter
    tension:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 20
      bond_compression: 0.2        # "compressing the cell by approximately 20%"
      bond_increments: 8
      pullback_step: 0.05          # pull back in steps of 5% of D until the force turns tensile
      pullback_increments: 4
      max_pullback_steps: 10
      elongation: 0.5              # 50% of L0
  adherent:
    compression:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 20
      compression: 0.5
  flat:
    compression:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 20
      compression: 0.5
    shear:
      enabled: true
      variants: [hybrid]
      prestress_increments: 4
      n_increments: 20
      top_displacement_fraction: 0.15
  dome:
    shear:
      enabled: true
      variants: [hybrid]
      prestress_increments: 4
      n_increments: 20

solver:
  linear_solver: pardiso           # measured fastest here (docs/solver.md)
  residual_rtol: 1.0e-6
  increment_rtol: 1.0e-6
  mt_stabilization_pN_per_um: 1.0         # pseudo-viscous force on centrosome + MT inner nodes; logged
  truss_slack_smoothing_strain: 1.0e-4   # rounds the tension-only kink; force error <= EA delta / 2
  max_iterations: 25
