# endopipe CI configuration: all four models on coarse meshes, to check the pipeline end to end
# quickly (not to reproduce the paper's numbers).  Keys not given take the schema defaults
# (the paper's values, as in config/config.yaml).

# Its own results tree, so a coarse run never overwrites the default config's outputs.
results_root: results/ci

models: [suspended, adherent, flat, dome, monolayer]

geometry:
  monolayer: {boundary: free_patch}   # the 7-cell patch; the periodic cell: study monolayer_boundary

mesh:
  size_factor: 2.5   # element sizes 2.5x the default
                     # (gap_elements becomes max(1, 2 / 2.5) = 1 across the slab gaps)
  monolayer_size_factor: 3.0   # the 7-cell monolayer: 38k DOFs, about a minute a solve

# The 7-cell flat monolayer (geometry.monolayer defaults: 1 ring, tied junctions) in shear and in
# stretch, the intact cells and the continuum-only ones.
cases:
  flat:
    wall_shear: {enabled: true, variants: [hybrid, no_CSK]}   # the isolated cell, beside the monolayer's centre cell
  monolayer:
    shear: {variants: [hybrid, no_CSK]}
    biaxial: {variants: [hybrid]}
    shear_stretch: {enabled: false}

# Studies on the CI meshes: small versions of the default ones (a few minutes in all).  Snakemake
# merges this file into config/config.yaml key by key, so the default studies not wanted here
# are switched off by name.
studies:
  flat_shear_cytoplasm_modulus: {enabled: false}
  af_pairs: {enabled: false}
  load_steps: {enabled: false}
  flat_compression_membrane: {enabled: false}
  mesh_convergence:
    description: Element size halved, size_factor 3 -> 1.5 (CI meshes).
    runs: [flat/shear/hybrid]
    sweep: {key: mesh.size_factor, values: [3.0, 1.5]}
  af_prestrain:
    description: Suspended-cell tension without and with the paper's AF prestrain (CI meshes).
    runs: [suspended/tension/hybrid]
    overrides: {mesh.size_factor: 3.0}
    sweep: {key: materials.actin_filament.prestrain, values: [0.0, -0.24]}
  flat_compression_faces:
    description: Flat compression with the bottom bonded or sliding (CI meshes).
    runs: [flat/compression/hybrid, flat/compression/no_CSK]
    overrides: {mesh.size_factor: 3.0}
    sweep: {key: cases.flat.compression.plates, values: [bonded_bottom, sliding]}
  flat_shear_top_face:
    description: Flat shear with each reading of cases.flat.shear.top_face (CI meshes).
    runs: [flat/shear/hybrid, dome/shear/hybrid]
    overrides: {mesh.size_factor: 3.0}
    sweep: {key: cases.flat.shear.top_face, values: [x_increment, rigid_increment, x_total]}
    quantities: [shear_force_pN, nucleus_max_eps1, cytoplasm_max_shear_strain]
  monolayer_elongation:
    description: The 7-cell monolayer's shear with regular and elongated (aspect ratio 2) cells, continuum only (CI meshes).
    runs: [monolayer/shear/no_CSK]
    sweep: {key: geometry.monolayer.elongation, values: [1.0, 2.0]}
    quantities: [centre_cell_nucleus_max_eps1, junction_vertex_to_midedge_traction_ratio, junction_force_max_pN]
  monolayer_boundary:
    description: The periodic cell (the infinite layer, the reference) against the 7-cell patch's centre cell and the isolated flat cell, in shear (CI meshes).
    runs: [monolayer/shear/hybrid, flat/wall_shear/hybrid]
    points:
      periodic: {geometry.monolayer.boundary: periodic}
      patch_7: {geometry.monolayer.boundary: free_patch}
    quantities: [centre_cell_nucleus_max_eps1, nucleus_max_eps1, centre_cell_junction_normal_traction_peak_Pa, centre_cell_substrate_force_x_pN, substrate_shear_force_pN]
  biaxial_strain: {enabled: false}
  biaxial_strain_coarse:         # a new name: the default's points are at size factor 2 and go to 10%
    description: Flat cell on an equibiaxially stretched substrate, 3 and 7% (CI meshes; 7% is the main tree's run).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK]
    points:
      strain_3pct: {cases.flat.biaxial.stretch_x: 0.03, cases.flat.biaxial.stretch_y: 0.03}
      strain_7pct: {cases.flat.biaxial.stretch_x: 0.07, cases.flat.biaxial.stretch_y: 0.07}
    quantities: [reaction_force_at_max, substrate_traction_x_pN_per_um, nucleus_max_eps1, cell_volume_change]
  biaxial_ratio: {enabled: false}
  biaxial_ratio_coarse:          # a new name: the default's points are at size factor 2
    description: Flat cell stretched 7% in x, stretch_y / stretch_x = 1, 0.5 and 0 (CI meshes; 1 is the main tree's run).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK]
    points:
      equibiaxial: {}
      half: {cases.flat.biaxial.stretch_y: 0.035}
      uniaxial: {cases.flat.biaxial.stretch_y: 0.0}
    quantities: [reaction_force_at_max, substrate_traction_x_pN_per_um, substrate_traction_y_pN_per_um, nucleus_max_eps1, cell_volume_change]
  compression_as_stretch: {enabled: false}
  compression_as_stretch_coarse:  # a new name: the default's runs every knockout at size factor 2
    description: Flat cell stretched 7% equibiaxially beside flat compression to 12.66%, bottom bonded or both faces sliding (CI meshes).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK, flat/compression/hybrid, flat/compression/no_CSK]
    overrides: {cases.flat.compression.compression_from_biaxial: true, cases.flat.compression.n_increments: 5}
    points:
      bonded_bottom: {}
      sliding: {cases.flat.compression.plates: sliding}
      sliding_soft_membrane: {cases.flat.compression.plates: sliding, materials.membrane.shear_modulus_Pa: {times: 1.0e-4}}
    quantities: [nucleus_max_eps1, nucleus_min_eps3, cell_volume_change, AF_max_force_pN]
  biaxial_moduli: {enabled: false}
  biaxial_moduli_coarse:          # a new name: the default's points are at size factor 2
    description: Flat cell stretched 7% with the continuum moduli scaled together or the nucleus's alone (CI meshes; default is the main tree's run).
    runs: [flat/biaxial/hybrid, flat/biaxial/no_CSK]
    points:
      default: {}
      moduli_x0.5: {materials.cytoplasm.shear_modulus_Pa: {times: 0.5}, materials.cytoplasm.bulk_modulus_Pa: {times: 0.5},
                    materials.nucleus.shear_modulus_Pa: {times: 0.5}, materials.nucleus.bulk_modulus_Pa: {times: 0.5}}
      moduli_x2: {materials.cytoplasm.shear_modulus_Pa: {times: 2.0}, materials.cytoplasm.bulk_modulus_Pa: {times: 2.0},
                  materials.nucleus.shear_modulus_Pa: {times: 2.0}, materials.nucleus.bulk_modulus_Pa: {times: 2.0}}
      nucleus_ratio_x0.5: {materials.nucleus.shear_modulus_Pa: {times: 0.5}, materials.nucleus.bulk_modulus_Pa: {times: 0.5}}
      nucleus_ratio_x2: {materials.nucleus.shear_modulus_Pa: {times: 2.0}, materials.nucleus.bulk_modulus_Pa: {times: 2.0}}
    quantities: [nucleus_max_eps1, nucleus_min_eps3, cell_volume_change, reaction_force_at_max]
  readings_compression: {enabled: false}
  readings_tension: {enabled: false}
  readings:                      # a new name: a study's points merge key by key with the default's
    description: Suspended tension under five cytoskeleton readings (CI meshes).
    runs: [suspended/tension/hybrid, suspended/tension/no_AF, suspended/tension/no_CSK]
    overrides: {mesh.size_factor: 3.0}
    points:
      default: {}
      mt_single_beam: {topology.mt_element: single_beam}
      fa_prism_proportions: {topology.sphere_fa_arrangement: prism_proportions}
      axis_along_diameter: {topology.sphere_load_axis: along_fa_hexagon_diameter}
      actin_first: {topology.prestress_order: actin_first}
    quantities: [reaction_force_at_max, force_ratio_to_hybrid, nucleus_max_eps1, prestress_AF_force_fraction, fa_bonded_count, MT_max_axial_force_pN]

  morris_small:                  # the plumbing of a sensitivity study: 2 Morris trajectories of 4 parameters
    description: Morris screening of four material parameters, 2 trajectories (10 points) at size factor 3 (CI; config/sensitivity.yaml is the study).
    runs: [suspended/compression/hybrid, suspended/compression/no_CSK, flat/shear/hybrid]
    overrides: {mesh.size_factor: 3.0}
    sensitivity:
      method: morris
      samples: 2
      levels: 4
      seed: 0
      resamples: 100
      parameters:
        cytoplasm_g: {key: materials.cytoplasm.shear_modulus_Pa, range: [85.0, 340.0], distribution: log_uniform}
        nucleus_g: {key: [materials.nucleus.shear_modulus_Pa, materials.nucleus.bulk_modulus_Pa], times: [0.5, 2.0], distribution: log_uniform}
        membrane_g: {key: materials.membrane.shear_modulus_Pa, times: [0.1, 10.0], distribution: log_uniform}
        af_prestrain: {key: materials.actin_filament.prestrain, range: [-0.30, -0.10]}
      outputs:
        compression_no_csk: {run: suspended/compression/no_CSK, quantity: force_ratio_to_hybrid, target: ko_susp_comp_nocsk}
        compression_nucleus: {run: suspended/compression/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_susp_comp}
        flat_shear_force: {run: flat/shear/hybrid, quantity: shear_force_pN, target: shear_force_flat}

validation:
  expected_failures:             # merged with the default's (whose studies are off here)
    readings/mt_single_beam:
      runs: [suspended/tension/hybrid]
      reason: "one straight beam per MT at size factor 3: an inverted element in the prestress, as readings_tension/mt_single_beam (docs/limitations.md)"
  compression_as_stretch_study: compression_as_stretch_coarse
  modulus_insensitivity_study: biaxial_moduli_coarse
