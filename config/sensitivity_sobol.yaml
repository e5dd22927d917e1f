# Overlay: Sobol' indices of the parameters the Morris screening (config/sensitivity.yaml) found
# dominant, meant for a cluster (config/README.md, "Sensitivity studies"):
#   snakemake --profile workflow/profiles/slurm --configfile config/sensitivity_sobol.yaml
# Two studies, each with the parameters that dominate its outputs in the screening: the forces
# and knockout ratios (membrane G, AF prestrain, FA latitude) and the nucleus strains (cytoplasm
# G and K/G, nucleus G, membrane G).  At N = 256: sobol_forces 256 x (3 + 2) = 1280 points x 7
# runs = 8,960 runs, sobol_strains 256 x (4 + 2) = 1536 points x 3 runs = 4,608 runs; 13,568
# runs at the screening's mean of 21.6 s per run at size factor 3 is about 81 core-hours (plus
# about 1.5 s of start-up per job).
# The membrane's G stays at or below the paper's: in the screening 75-88% of the samples with
# it at 2.15x or 10x the paper's had a failed run (docs/limitations.md), and Saltelli's design
# cannot lose a point.
# A worked example at a small N on two cores (README):
#   snakemake -j2 --configfile config/sensitivity_sobol.yaml --config results_root=results/sensitivity_sobol_n4 \
#     studies='{sobol_forces: {sensitivity: {samples: 4}}, sobol_strains: {sensitivity: {samples: 4}}}'

results_root: results/sensitivity_sobol

mesh:
  size_factor: 3.0

studies:                         # the default studies off by name (this overlay is the screening)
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
  sobol_forces:
    description: Sobol' indices of the suspended cell's forces and knockout ratios and of the flat shear force over the three parameters that dominate them in the Morris screening, at size factor 3.
    runs: [suspended/tension/hybrid, suspended/tension/no_AF, suspended/tension/no_CSK,
           suspended/compression/hybrid, suspended/compression/no_AF, suspended/compression/no_CSK,
           flat/shear/hybrid]
    overrides: {mesh.size_factor: 3.0}
    sensitivity:
      method: sobol
      samples: 256
      seed: 0
      parameters:
        membrane_g:
          key: materials.membrane.shear_modulus_Pa
          times: [0.1, 1.0]
          distribution: log_uniform
          why: "the screening's range below the paper's value: above it most samples failed (docs/limitations.md)"
        af_prestrain:
          key: materials.actin_filament.prestrain
          range: [-0.30, -0.10]
          why: "paper -0.24 'experimentally measured'; its measured spread is not given"
        fa_latitude:
          key: topology.sphere_fa_latitude_deg
          range: [15.0, 40.0]
          why: "our choice atan(1/2) = 26.6 deg (the paper's Figure 2 gives no angle)"
      outputs:
        tension_force:      {run: suspended/tension/hybrid, quantity: reaction_force_at_max, target: tens_force_max}
        tension_modulus:    {run: suspended/tension/hybrid, quantity: secant_modulus, target: tens_modulus_model}
        tension_no_csk:     {run: suspended/tension/no_CSK, quantity: force_ratio_to_hybrid, target: ko_susp_tens_nocsk}
        tension_no_af:      {run: suspended/tension/no_AF, quantity: force_ratio_to_hybrid, target: ko_susp_tens_noaf}
        compression_no_csk: {run: suspended/compression/no_CSK, quantity: force_ratio_to_hybrid, target: ko_susp_comp_nocsk}
        compression_no_af:  {run: suspended/compression/no_AF, quantity: force_ratio_to_hybrid, target: ko_susp_comp_noaf}
        flat_shear_force:   {run: flat/shear/hybrid, quantity: shear_force_pN, target: shear_force_flat}
  sobol_strains:
    description: Sobol' indices of the nucleus strains over the four parameters that dominate them in the Morris screening, at size factor 3.
    runs: [suspended/tension/hybrid, suspended/compression/hybrid, flat/compression/hybrid]
    overrides: {mesh.size_factor: 3.0}
    sensitivity:
      method: sobol
      samples: 256
      seed: 0
      parameters:
        cytoplasm_g:
          key: materials.cytoplasm.shear_modulus_Pa
          range: [12.5, 340.0]
          distribution: log_uniform
          why: "as the screening: from the 12.5 Pa the paper's flat shear force implies to twice the paper's"
        cytoplasm_k_over_g:
          key: materials.cytoplasm.bulk_modulus_Pa
          ratio_to: materials.cytoplasm.shear_modulus_Pa
          range: [2.2, 50.0]
          distribution: log_uniform
          why: "Poisson's ratio 0.30-0.49"
        nucleus_g:
          key: [materials.nucleus.shear_modulus_Pa, materials.nucleus.bulk_modulus_Pa]
          times: [0.5, 2.0]
          distribution: log_uniform
          why: "halved to doubled with its K/G kept"
        membrane_g:
          key: materials.membrane.shear_modulus_Pa
          times: [0.1, 1.0]
          distribution: log_uniform
          why: "the screening's range below the paper's value: above it most samples failed (docs/limitations.md)"
      outputs:
        tension_nucleus:    {run: suspended/tension/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_susp_tens}
        compression_nucleus: {run: suspended/compression/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_susp_comp}
        flat_nucleus:       {run: flat/compression/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_flat_comp}

validation:
  mesh_convergence_study: ""
  compression_as_stretch_study: ""
  modulus_insensitivity_study: ""
