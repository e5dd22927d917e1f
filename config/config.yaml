# endopipe default configuration: the paper's models (every key explicit).
# Units: um, pN, Pa (1 Pa = 1 pN/um^2).  Every key is documented in config/README.md and
# checked against workflow/schemas/config.schema.yaml.  Write large numbers as 1.2e+9 or
# 1.2e9 (both are read as numbers).

results_root: results             # every output of this config (config/ci.yaml: results/ci)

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
  monolayer:                       # beyond the paper: its cells on the hexagonal lattice (models: [..., monolayer]; config/monolayer.yaml)
    rings: 1                       # 1 ring of neighbours: 7 cells; 2: 19
    cell_shape: flat
    elongation: 1.0                # aspect ratio along the flow (x), area kept
    junction: tied                 # tied: shared nodes; springs: materials.junction
    boundary: periodic             # one cell tied to its images (the layer's interior); free_patch: the rings above, free outside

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
  junction:                        # the monolayer's spring junctions: no published value found, so none assumed
    normal_stiffness_Pa_per_um: null
    tangential_stiffness_Pa_per_um: null   # null: the normal one

# ---- mesh (keys of the mesher) ----
mesh:
  order: 2
  seed: 0
  size_factor: 1.0
  monolayer_size_factor: null      # null: size_factor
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
  sphere_load_axis: normal_to_fa_hexagons      # or along_fa_hexagon_diameter (config/README.md)
  sphere_fa_arrangement: latitude  # hexagons at -/+ sphere_fa_latitude_deg; or prism_proportions (1.146 deg)
  adherent_fa_height_fraction: 0.2 # FA ring 1.6 um above the substrate, at the periphery
  adherent_fa_azimuth_offset_deg: 15.0   # FA mirror pairs across yz: bundles along x
  ab_max_angle_to_x_deg: 10.0      # "longitudinal" bundles
  centrosome_offset_um: 0.5        # gap to the nucleus surface, horizontal
  centrosome_azimuth_deg: 30.0     # between two FA azimuths
  mt_element: beam_chain           # or single_beam: one straight element per MT (config/README.md)
  mt_route: spiral                 # or shortest_clear: straight where clear, else round the nucleus
  prestress_order: together        # MTs and IFs present in the prestress step; or actin_first (config/README.md)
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
      solver: {}                  # this case's own solver keys over the solver section (cases.<model>.<case>.solver)
      compression: 0.5             # plate travel / diameter
      pole_support: free           # or pinned: the top pole held in x, y (README, "Supports of the suspended compression")
      plate_contact: bonded        # the cell adheres to the microplates; or frictionless, held (the paper's prescribed flattening)
    tension:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 20
      solver: {}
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
      solver: {}
      compression: 0.5
  flat:
    compression:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 20
      solver: {}
      compression: 0.5
      plates: bonded_bottom        # prescribed faces, bottom bonded; or sliding, contact (config/README.md)
      compression_from_biaxial: false  # true: compress to 1 - 1/((1+stretch_x)(1+stretch_y)) of cases.flat.biaxial (study compression_as_stretch)
    shear:
      enabled: true
      variants: [hybrid]
      prestress_increments: 4
      n_increments: 20
      solver: {}
      top_displacement_fraction: 0.15
      top_face: x_increment        # x from the prestressed state, y and z free; or rigid_increment, x_total (config/README.md)
    biaxial:                       # bottom bonded to a substrate stretched in plane (the paper's discussion), top free
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      stretch_x: 0.07              # 7% (Meza et al. 2019, healthy coronary artery)
      stretch_y: 0.07
    wall_shear:                    # off: the isolated cell under the monolayer's wall shear stress (config/monolayer.yaml)
      enabled: false
      variants: [hybrid, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      wall_shear_stress_Pa: 1.0
      substrate: bonded
  dome:
    shear:
      enabled: true
      variants: [hybrid]
      prestress_increments: 4
      n_increments: 20
      solver: {}
    biaxial:
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      stretch_x: 0.07
      stretch_y: 0.07
    wall_shear:                    # off: the isolated cell under the monolayer's wall shear stress (config/monolayer.yaml)
      enabled: false
      variants: [hybrid, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      wall_shear_stress_Pa: 1.0
      substrate: bonded
  monolayer:                       # geometry.monolayer; Meza et al. 2019's healthy coronary pair: 1 Pa, 7%
    shear:                         # wall shear stress on every apical face
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      wall_shear_stress_Pa: 1.0
      substrate: bonded            # fa_only: the bottom FAs fixed, the rest sliding (held in z)
    biaxial:                       # the substrate stretched about the centre cell
      enabled: true
      variants: [hybrid, no_AF, no_MT, no_IF, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      stretch_x: 0.07
      stretch_y: 0.07
      substrate: bonded
    shear_stretch:                 # both at once
      enabled: true
      variants: [hybrid, no_CSK]
      prestress_increments: 4
      n_increments: 5
      solver: {}
      wall_shear_stress_Pa: 1.0
      stretch: 0.07
      substrate: bonded

solver:
  linear_solver: pardiso-single    # single-precision factorisation refined to double: pardiso's iterates, 1.5-1.9x faster (docs/solver.md)
  linear_forcing: 0.1              # inexact Newton: directions solved only to this relative residual; 0 = full accuracy
  correction_estimate: false       # true: converged when the next correction, estimated on the last factor, meets increment_rtol
  residual_rtol: 1.0e-6
  increment_rtol: 1.0e-6
  mt_stabilization_pN_per_um: 1.0         # pseudo-viscous force on centrosome + MT inner nodes; logged
  sphere_tilt_stabilization_pN_per_um: 1.0  # the same on the sphere's top pole (x, y) between plates/pipettes
  truss_slack_smoothing_strain: 1.0e-4   # rounds the tension-only kink; force error <= EA delta / 2
  max_iterations: 25
  easy_iterations: 4                    # increment control: at most this many Newton iterations per contact set grows the next increment
  hard_iterations: 0                    # at least this many shrinks it (0: off); must exceed easy_iterations
  increment_growth: 1.5                 # the factor of that growth (and shrinking)
  max_increment_factor: 2.0             # the largest increment: this x 1 / n_increments
  grow_after_bonding: true              # false: an increment in which nodes bonded to a plate never grows the next
  contact_releases_per_increment: 1      # 0: nodes stay stuck to frictionless plates, pulling (~1% of the force mid-range)
  contact_pass_rtol: 1.0e-6             # = residual_rtol: off; 1e-3 = loose passes while the contact set changes
  contact: active_set                   # penalty, augmented_lagrangian: frictionless plates push back with a spring
  contact_penalty_factor: 100.0         # the spring: this x the candidates' mean normal stiffness (penetration = node force / k)
  contact_penalty_smoothing_um: 0.0     # C1 rounding of the penalty's kink over this width
  contact_penetration_tol_um: 1.0e-4    # augmented_lagrangian: passes until the multipliers settle to this
  contact_update: in_newton             # releases inside Newton near convergence, no new pass; passes: after converged passes only
  contact_update_on_cycle: cap          # passes: stop in-Newton changes where the contact set cycles (docs/solver.md)
  contact_update_rtol: 1.0e-3           # in_newton: changes at iterates with free residual <= this x F_ref
  contact_update_max_in_newton: 10      # in_newton: changes per increment before passes take over
  contact_status_rounds: 10             # penalty: re-solves of a direction for the contact status it predicts
  predictor: none                       # secant: each increment starts from the last one extrapolated

# ---- output of every run folder (config/README.md, "output") ----
output:
  state_series: true                    # states.pvd + states/increment_NNNN.vtu, one per converged increment

# ---- what the jobs ask a cluster's scheduler for; changes no result (config/README.md, "resources") ----
resources:
  runtime_scale: 1.0                    # a solve's time limit: ceil(this x its estimate) + 2 min

# ---- studies (config/README.md, "Studies"): each point is an ordinary job under results/studies/ ----
studies:
  mesh_convergence:                # paper Section 2.5: halving h changed nucleus strains by 3-4%
    description: Element size halved, from twice the default to the default (size_factor 2 -> 1).
    runs: [suspended/tension/hybrid, flat/shear/hybrid]
    sweep: {key: mesh.size_factor, values: [2.0, 1.0]}
    quantities: [reaction_force_at_max, shear_force_pN, nucleus_max_eps1, nucleus_eps1_p99, nucleus_min_eps3, cytoplasm_max_shear_strain]
  flat_shear_cytoplasm_modulus:    # why our shear force is ~47x the paper's: F_S grows with G
    description: Flat-cell shear force against the cytoplasm's shear modulus (paper 759 pN implies ~12.5 Pa).
    runs: [flat/shear/hybrid]
    overrides: {mesh.size_factor: 2.0}
    sweep: {key: materials.cytoplasm.shear_modulus_Pa, values: [12.5, 42.5, 85.0, 170.0]}
    quantities: [shear_force_pN, shear_stress, nucleus_max_eps1, cytoplasm_max_shear_strain]
  af_prestrain:                    # the prestrain the paper fixes at -0.24, from none to the paper's
    description: Suspended-cell tension against the actin-filament prestrain.
    runs: [suspended/tension/hybrid]
    overrides: {mesh.size_factor: 2.0}
    sweep: {key: materials.actin_filament.prestrain, values: [0.0, -0.08, -0.16, -0.24]}
  load_steps:                      # how much the results depend on the load-step sequence
    description: Suspended compression with 10, 20 and 40 initial increments (the step size then adapts).
    runs: [suspended/compression/hybrid, suspended/compression/no_CSK]
    overrides: {mesh.size_factor: 2.0}
    sweep: {key: cases.suspended.compression.n_increments, values: [10, 20, 40]}
    quantities: [reaction_force_at_max, nucleus_max_eps1, nucleus_min_eps3, newton_iterations]
  flat_compression_faces:          # the paper: "symmetrically on top and on the bottom side", no word on sliding
    description: Flat compression with the bottom bonded to the substrate (default) or sliding like the top.
    runs: [flat/compression/hybrid, flat/compression/no_CSK]
    overrides: {mesh.size_factor: 2.0}
    sweep: {key: cases.flat.compression.plates, values: [bonded_bottom, sliding]}
    quantities: [reaction_force_at_max, nucleus_max_eps1, nucleus_min_eps3, prestress_cell_volume_change]
  flat_shear_top_face:             # the paper: "prescribed displacements ... in x-direction", from which state it does not say
    description: Flat shear with the top face moved in x from the prestressed state (default), rigidly from it, or to a total x displacement from the undeformed mesh.
    runs: [flat/shear/hybrid, flat/shear/no_CSK, dome/shear/hybrid]
    overrides: {mesh.size_factor: 2.0}
    sweep: {key: cases.flat.shear.top_face, values: [x_increment, rigid_increment, x_total]}
    quantities: [shear_force_pN, nucleus_max_eps1, cytoplasm_max_shear_strain]
  readings_tension:                # the cytoskeleton readings the paper leaves open (config/README.md, "Readings")
    description: Suspended tension at 50% under each cytoskeleton reading, one at a time from the default, and the turned axis with the prism's proportions.
    runs: [suspended/tension/hybrid, suspended/tension/no_AF, suspended/tension/no_MT, suspended/tension/no_IF, suspended/tension/no_CSK]
    overrides: {mesh.size_factor: 3.0}
    points: &readings
      default: {}
      mt_single_beam: {topology.mt_element: single_beam}
      mt_shortest_route: {topology.mt_route: shortest_clear}
      fa_prism_proportions: {topology.sphere_fa_arrangement: prism_proportions}
      axis_along_diameter: {topology.sphere_load_axis: along_fa_hexagon_diameter}
      af_36: {topology.af_pairs: layers_and_verticals}
      actin_first: {topology.prestress_order: actin_first}
      diameter_and_prism: {topology.sphere_load_axis: along_fa_hexagon_diameter, topology.sphere_fa_arrangement: prism_proportions}
    quantities: [reaction_force_at_max, force_ratio_to_hybrid, nucleus_max_eps1, prestress_AF_force_fraction, prestress_fa_displacement_mean_um, prestress_cell_volume_change, prestress_MT_max_compression_pN, fa_bonded_count, MT_max_axial_force_pN, IF_max_force_pN]
  readings_compression:            # the same readings in compression, and the determinate supports
    description: Suspended compression at 50% under each cytoskeleton reading (bonded plates, the default), and between frictionless plates with the pole pinned or free, or held plates with the pole free.
    runs: [suspended/compression/hybrid, suspended/compression/no_AF, suspended/compression/no_CSK]
    overrides: {mesh.size_factor: 3.0}
    points:
      <<: *readings
      frictionless_pole_pinned: {cases.suspended.compression.pole_support: pinned, cases.suspended.compression.plate_contact: frictionless}
      frictionless_pole_free: {cases.suspended.compression.pole_support: free, cases.suspended.compression.plate_contact: frictionless}
      held_plates_pole_free: {cases.suspended.compression.pole_support: free, cases.suspended.compression.plate_contact: held}
    quantities: [reaction_force_at_max, force_ratio_to_hybrid, nucleus_max_eps1, nucleus_eps1_p99, prestress_AF_force_fraction, fa_bonded_count, MT_max_axial_force_pN, IF_max_force_pN, newton_iterations]
  flat_compression_membrane:       # why our flat nucleus strain is about a third of the paper's 0.25
    description: Flat compression (faces sliding, no cytoskeleton) against the membrane's shear modulus, which holds the slab's lateral expansion.
    runs: [flat/compression/no_CSK]  # hybrid with a softer membrane fails at 46-54% (sliding faces, size factor 2)
    overrides: {mesh.size_factor: 2.0, cases.flat.compression.plates: sliding}
    sweep: {key: materials.membrane.shear_modulus_Pa, values: [3.3e+1, 3.3e+3, 3.3e+5]}
    quantities: [reaction_force_at_max, nucleus_max_eps1, nucleus_min_eps3]
  biaxial_strain:                  # the paper's discussion: biaxial tension is the real load in the arterial wall
    description: Flat cell on an equibiaxially stretched substrate, 3 to 10% (Meza et al. 2019 - 7% healthy coronary artery, 3-5% near a stenosis).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK]
    overrides: {mesh.size_factor: 2.0}
    points:
      strain_3pct: {cases.flat.biaxial.stretch_x: 0.03, cases.flat.biaxial.stretch_y: 0.03}
      strain_5pct: {cases.flat.biaxial.stretch_x: 0.05, cases.flat.biaxial.stretch_y: 0.05}
      strain_7pct: {cases.flat.biaxial.stretch_x: 0.07, cases.flat.biaxial.stretch_y: 0.07}
      strain_10pct: {cases.flat.biaxial.stretch_x: 0.10, cases.flat.biaxial.stretch_y: 0.10}
    quantities: [reaction_force_at_max, substrate_traction_x_pN_per_um, substrate_traction_y_pN_per_um, nucleus_max_eps1, cytoplasm_max_shear_strain, cell_volume_change]
  biaxial_ratio:                   # an artery's circumferential and axial strains differ
    description: Flat cell stretched 7% in x, with stretch_y / stretch_x = 1, 0.5 and 0 (equibiaxial to uniaxial).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK]
    overrides: {mesh.size_factor: 2.0}
    points:
      equibiaxial: {cases.flat.biaxial.stretch_x: 0.07, cases.flat.biaxial.stretch_y: 0.07}
      half: {cases.flat.biaxial.stretch_x: 0.07, cases.flat.biaxial.stretch_y: 0.035}
      uniaxial: {cases.flat.biaxial.stretch_x: 0.07, cases.flat.biaxial.stretch_y: 0.0}
    quantities: [reaction_force_at_max, substrate_traction_x_pN_per_um, substrate_traction_y_pN_per_um, nucleus_max_eps1, nucleus_min_eps3, cytoplasm_max_shear_strain, cell_volume_change]
  compression_as_stretch:          # the paper's discussion: "compression (in radial direction) represents an approximate equivalent of biaxial tension"
    description: Flat cell stretched 7% equibiaxially on its substrate beside flat compression to the thickness strain that stretch gives an incompressible solid (1 - 1/1.07^2 = 12.66%), with the bottom bonded (the paper's compression, our default reading) or both faces sliding (the homogeneous equivalent).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_AF, flat/biaxial/no_MT, flat/biaxial/no_IF, flat/biaxial/no_CSK,
           flat/compression/hybrid, flat/compression/no_AF, flat/compression/no_MT, flat/compression/no_IF, flat/compression/no_CSK]
    overrides: {mesh.size_factor: 2.0, cases.flat.compression.compression_from_biaxial: true, cases.flat.compression.n_increments: 5}
    points:
      bonded_bottom: {}
      sliding: {cases.flat.compression.plates: sliding}
      sliding_soft_membrane: {cases.flat.compression.plates: sliding, materials.membrane.shear_modulus_Pa: {times: 1.0e-4}}
    quantities: [nucleus_max_eps1, nucleus_min_eps3, nucleus_eps1_p99, cell_volume_change, AF_max_force_pN, MT_max_axial_force_pN]
  biaxial_moduli:                  # EURASIP J. Adv. Signal Process. 2010, 616091: under a prescribed substrate stretch the shape hardly depends on the absolute modulus, but on the nucleus/cytoplasm ratio
    description: Flat cell stretched 7% equibiaxially (the main case; the hybrid fails at 13% of the EURASIP study's 15%) with the cytoplasm's and nucleus's moduli scaled together by 0.5 and 2 (the shape should not change) or the nucleus's alone (the nucleus/cytoplasm ratio; it should).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK]
    overrides: {mesh.size_factor: 2.0}
    points:
      default: {}
      moduli_x0.5: {materials.cytoplasm.shear_modulus_Pa: {times: 0.5}, materials.cytoplasm.bulk_modulus_Pa: {times: 0.5},
                    materials.nucleus.shear_modulus_Pa: {times: 0.5}, materials.nucleus.bulk_modulus_Pa: {times: 0.5}}
      moduli_x2: {materials.cytoplasm.shear_modulus_Pa: {times: 2.0}, materials.cytoplasm.bulk_modulus_Pa: {times: 2.0},
                  materials.nucleus.shear_modulus_Pa: {times: 2.0}, materials.nucleus.bulk_modulus_Pa: {times: 2.0}}
      nucleus_ratio_x0.5: {materials.nucleus.shear_modulus_Pa: {times: 0.5}, materials.nucleus.bulk_modulus_Pa: {times: 0.5}}
      nucleus_ratio_x2: {materials.nucleus.shear_modulus_Pa: {times: 2.0}, materials.nucleus.bulk_modulus_Pa: {times: 2.0}}
    quantities: [nucleus_max_eps1, nucleus_min_eps3, nucleus_eps1_p99, cell_volume_change, reaction_force_at_max]

# ---- the reproduction check (results/validation.csv); every tolerance with its reason ----
validation:
  default_relative_tolerance: 0.1
  several_times_factor: 2.0        # "several times stiffer" read as at least 2x
  mesh_convergence_study: mesh_convergence
  compression_as_stretch_study: compression_as_stretch   # the paper's compression-as-stretch claim
  modulus_insensitivity_study: biaxial_moduli            # the EURASIP 2010 modulus claim
  monolayer_elongation_study: monolayer_elongation       # regular against elongated cells (with a monolayer)
  monolayer_boundary_study: monolayer_boundary           # the periodic cell against the patches (with a monolayer)
  equivalence_relative_tolerance: 0.15   # as the nucleus-strain targets: a difference we accept between two models is "approximately"
  modulus_relative_tolerance: 0.1        # the default relative tolerance: "hardly depends" <= it < "does depend"
  tolerances:
    nuc_eps1_susp_comp: {relative: 0.15, reason: "peak nucleus strain: mesh-sensitive (paper 3-4% on halving h) and sensitive to the AF set, which the paper does not give in full"}
    nuc_eps1_susp_tens: {relative: 0.15, reason: "as nuc_eps1_susp_comp"}
    nuc_eps1_adh_comp: {relative: 0.15, reason: "as nuc_eps1_susp_comp; the adherent FA/AB layout is our reading of the missing Figure 4"}
    nuc_eps1_flat_comp: {relative: 0.15, reason: "as nuc_eps1_susp_comp"}
    shear_force_flat: {relative: 0.1, reason: "a force of a nearly linear shear follows from G gamma A (closed form); 10% covers the membrane and the prestress"}
    shear_stress_flat: {relative: 0.1, reason: "as shear_force_flat"}
    nuc_eps1_flat_shear: {relative: 0.15, reason: "as nuc_eps1_susp_comp"}
    nuc_eps1_dome_shear: {relative: 0.15, reason: "as nuc_eps1_susp_comp; the dome profile is our choice"}
    cyto_shear_flat: {relative: 0.15, reason: "peak of a field over the mesh: as the nucleus strains"}
    cyto_shear_dome: {relative: 0.15, reason: "as cyto_shear_flat"}
    tens_force_max: {relative: 0.1, reason: "force at 50% of L0; L0 comes from an interpolated zero crossing (pipette protocol)"}
    tens_area: {relative: 0.01, reason: "the meshed sphere's section through the centre against the paper's meshed section (0.05% below pi R^2): a check of the geometry and of the mesh's faceting"}
    tens_modulus_model: {relative: 0.1, reason: "as tens_force_max"}
    tens_modulus_exp: {absolute: 700.0, reason: "the experimental spread 2.6 +/- 0.7 kPa as the paper quotes it"}
    ko_susp_comp_nocsk: {absolute: 0.05, reason: "ratio of two forces on the same mesh: mesh errors largely cancel; 0.05 separates 'some 32%' from a different effect"}
    ko_susp_comp_noaf: {absolute: 0.05, reason: "as ko_susp_comp_nocsk"}
    ko_susp_tens_nocsk: {absolute: 0.05, reason: "as ko_susp_comp_nocsk"}
    ko_susp_tens_noaf: {absolute: 0.05, reason: "as ko_susp_comp_nocsk"}
    mesh_refinement: {relative: 0.15, reason: "the signed change of largest magnitude of the force and nucleus eps1 (peak, p99) on halving h to the paper's density against the paper's increase of 3-4% (3.5% +/- 15%: 2.98-4.03%); a mesh error, not a physical value"}
  expected_failures:               # study runs documented to fail (docs/limitations.md); any other failure fails the check
    readings_tension/mt_single_beam:
      runs: [suspended/tension/hybrid, suspended/tension/no_IF]
      reason: "one straight beam per MT at size factor 3: an inverted element in the prestress at 95.5% after 14 cut-backs (docs/limitations.md)"
    readings_compression/mt_single_beam:
      runs: [suspended/compression/hybrid]
      reason: "as readings_tension/mt_single_beam: the same prestress fails (docs/limitations.md)"
    readings_compression/frictionless_pole_free:
      runs: [suspended/compression/hybrid]
      reason: "frictionless plates, pole free: the prestressed cell rolls over and fails at 18.4% with inverted elements (docs/limitations.md)"
  required:                        # must agree, else the final check fails (after the report)
    - consistency_all_runs_converged
    - consistency_plate_forces_balance
    - consistency_shear_force_control
    - consistency_no_csk_no_filament_force
