# Overlay: the endothelium, a monolayer of the paper's cells joined by junctions (report section
# "The monolayer"; docs/monolayer.md).  One file over the default config:
#   snakemake -j2 --configfile config/monolayer.yaml
# Its own results tree (results/monolayer): the 7-cell monolayer at the paper's density
# (every knockout in shear and in stretch), the isolated flat cell under the same wall shear
# stress (the paper's own cases are off here: the default config runs them), and the monolayer's
# eight studies at size factor 3 (the last, the periodic cell against the patches).  Time on 2 cores:
# README.

results_root: results/monolayer

models: [flat, monolayer]

geometry:
  monolayer: {boundary: free_patch}   # the 7-cell patch; the periodic cell beside it: study monolayer_boundary

mesh:
  size_factor: 1.0               # the isolated flat cell, at the monolayer's density (the default's)
  monolayer_size_factor: 1.0     # the paper's density: 7 cells, 200k DOFs, 3.2 GB; the hybrid shear 22.5 min and the hybrid stretch 25.2 min on one core, the finest under 30 min (benchmarks/RESULTS.md, section 17); size factor 2: 50k DOFs, 2 min

cases:
  flat:
    compression: {enabled: false}
    shear: {enabled: false}
    biaxial: {enabled: false}
    wall_shear: {enabled: true}  # the isolated cell under the same wall shear stress

studies:                         # the default studies off by name (this overlay is the monolayer's)
  mesh_convergence: {enabled: false}
  flat_shear_cytoplasm_modulus: {enabled: false}
  af_prestrain: {enabled: false}
  load_steps: {enabled: false}
  flat_compression_faces: {enabled: false}
  flat_shear_top_face: {enabled: false}
  readings_tension: {enabled: false}
  readings_compression: {enabled: false}
  flat_compression_membrane: {enabled: false}
  biaxial_strain: {enabled: false}
  biaxial_ratio: {enabled: false}
  compression_as_stretch: {enabled: false}
  biaxial_moduli: {enabled: false}
  monolayer_shear_stress:
    description: The 7-cell monolayer under wall shear stresses of 0.5 to 4 Pa (arterial wall shear stress is about 0-7 Pa; Meza et al. 2019 used 0.7-3.7 Pa).
    runs: [monolayer/shear/hybrid, monolayer/shear/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0}
    sweep: {key: cases.monolayer.shear.wall_shear_stress_Pa, values: [0.5, 1.0, 2.0, 4.0]}
    quantities: [centre_cell_nucleus_max_eps1, junction_normal_traction_peak_Pa, junction_force_max_pN, substrate_shear_force_pN]
  monolayer_stretch:
    description: The 7-cell monolayer on a substrate stretched equibiaxially by 3 to 10% (Meza et al. 2019 - 7% healthy coronary artery, 3-5% near a stenosis).
    runs: [monolayer/biaxial/hybrid, monolayer/biaxial/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0}
    points:
      strain_3pct: {cases.monolayer.biaxial.stretch_x: 0.03, cases.monolayer.biaxial.stretch_y: 0.03}
      strain_5pct: {cases.monolayer.biaxial.stretch_x: 0.05, cases.monolayer.biaxial.stretch_y: 0.05}
      strain_7pct: {cases.monolayer.biaxial.stretch_x: 0.07, cases.monolayer.biaxial.stretch_y: 0.07}
      strain_10pct: {cases.monolayer.biaxial.stretch_x: 0.10, cases.monolayer.biaxial.stretch_y: 0.10}
    quantities: [centre_cell_nucleus_max_eps1, junction_normal_traction_peak_Pa, junction_force_max_pN, substrate_force_x_pN]
  monolayer_junction_stiffness:
    description: Spring junctions over two decades of stiffness per area, 50, 500 and 5000 Pa/um - a junction as compliant as a cytoplasm layer (E = 500 Pa) 10, 1 and 0.1 um thick; no published value was found - beside the tied reading (the main run).
    runs: [monolayer/shear/hybrid, monolayer/shear/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0, geometry.monolayer.junction: springs}
    sweep: {key: materials.junction.normal_stiffness_Pa_per_um, values: [50.0, 500.0, 5000.0]}
    quantities: [centre_cell_nucleus_max_eps1, junction_normal_traction_peak_Pa, junction_shear_traction_peak_Pa, junction_vertex_to_midedge_traction_ratio]
  monolayer_rings:
    description: 7 cells (1 ring) against 19 (2 rings) - how much the patch's border reaches its centre cell.
    runs: [monolayer/shear/hybrid, monolayer/shear/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0}
    sweep: {key: geometry.monolayer.rings, values: [1, 2]}
    quantities: [centre_cell_nucleus_max_eps1, centre_cell_substrate_force_x_pN, junction_force_max_pN]
  monolayer_cell_shape:
    description: A monolayer of flat cells against one of dome cells (the paper's two endothelial shapes), in shear.
    runs: [monolayer/shear/hybrid, monolayer/shear/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0}
    sweep: {key: geometry.monolayer.cell_shape, values: [flat, dome]}
    quantities: [centre_cell_nucleus_max_eps1, junction_normal_traction_peak_Pa, apical_area_um2]
  monolayer_elongation:
    description: Regular (aspect ratio 1) against elongated (2) cells along the flow, in shear (the paper - "the differences cannot be pronounced"); its first point is the reference of validation row monolayer_elongation_not_pronounced.
    runs: [monolayer/shear/hybrid, monolayer/shear/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0}
    sweep: {key: geometry.monolayer.elongation, values: [1.0, 2.0]}
    quantities: [centre_cell_nucleus_max_eps1, junction_normal_traction_peak_Pa, junction_vertex_to_midedge_traction_ratio]
  monolayer_meza_pairs:
    description: 'Meza et al. 2019''s three pairs of wall shear stress and cyclic strain - healthy coronary artery 1 Pa with 7%, near a stenosis 3.7 Pa with 3%, recirculation zone 0.7 Pa with 5% - at their peak.'
    runs: [monolayer/shear_stretch/hybrid, monolayer/shear_stretch/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0}
    points:
      healthy: {cases.monolayer.shear_stretch.wall_shear_stress_Pa: 1.0, cases.monolayer.shear_stretch.stretch: 0.07}
      stenosis: {cases.monolayer.shear_stretch.wall_shear_stress_Pa: 3.7, cases.monolayer.shear_stretch.stretch: 0.03}
      recirculation: {cases.monolayer.shear_stretch.wall_shear_stress_Pa: 0.7, cases.monolayer.shear_stretch.stretch: 0.05}
    quantities: [centre_cell_nucleus_max_eps1, junction_normal_traction_peak_Pa, junction_force_max_pN, substrate_force_x_pN]

  monolayer_boundary:
    description: The infinite layer (the periodic cell, the reference) against the centre cells of the 7- and 19-cell patches and the isolated flat cell, in shear, in stretch and in both - how many rings a patch needs before its centre is the interior of a confluent endothelium (report table "The infinite layer").
    runs: [monolayer/shear/hybrid, monolayer/shear/no_CSK, monolayer/biaxial/hybrid, monolayer/biaxial/no_CSK,
           monolayer/shear_stretch/hybrid, monolayer/shear_stretch/no_CSK,
           flat/wall_shear/hybrid, flat/wall_shear/no_CSK, flat/biaxial/hybrid, flat/biaxial/no_CSK]
    overrides: {mesh.monolayer_size_factor: 3.0, mesh.size_factor: 3.0}
    points:
      periodic: {geometry.monolayer.boundary: periodic}
      patch_7: {geometry.monolayer.boundary: free_patch, geometry.monolayer.rings: 1}
      patch_19: {geometry.monolayer.boundary: free_patch, geometry.monolayer.rings: 2}
    quantities: [centre_cell_nucleus_max_eps1, centre_cell_nucleus_eps1_p99, nucleus_max_eps1, centre_cell_junction_normal_traction_peak_Pa, centre_cell_junction_shear_traction_peak_Pa, centre_cell_substrate_force_x_pN, substrate_shear_force_pN]

validation:
  required:                      # the plate and shear-force consistency rows need cases this overlay does not run
    - consistency_all_runs_converged
    - consistency_no_csk_no_filament_force
