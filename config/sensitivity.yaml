# Overlay: Morris screening of the parameters the paper leaves open or gives loosely, against the
# paper's numbers (config/README.md, "Sensitivity studies"; report section "What the numbers
# depend on").  One file over the default config:
#   snakemake -j2 --configfile config/sensitivity.yaml
# Its own results tree (results/sensitivity): the main runs there are at the CI density
# (size factor 3, for the report's other sections), the default studies are off, and the
# screening's 40 sample points run 8 jobs each at size factor 3.  Time on 2 cores: README.

results_root: results/sensitivity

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
  morris_screening:
    description: Morris screening (4 trajectories, 4 levels) of nine parameters the paper leaves open or gives loosely, against ten of the paper's numbers, at size factor 3.
    runs: [suspended/tension/hybrid, suspended/tension/no_AF, suspended/tension/no_CSK,
           suspended/compression/hybrid, suspended/compression/no_AF, suspended/compression/no_CSK,
           flat/compression/hybrid, flat/shear/hybrid]
    overrides: {mesh.size_factor: 3.0}
    sensitivity: &screening
      method: morris
      samples: 4
      levels: 4
      seed: 0
      parameters: &parameters
        membrane_thickness:
          key: materials.membrane.thickness_um
          range: [0.005, 0.02]
          distribution: log_uniform
          why: "paper 10 nm; a lipid bilayer is 4-5 nm, with its cortex-bound layer up to twice the paper's"
        membrane_g:
          key: materials.membrane.shear_modulus_Pa
          times: [0.1, 10.0]
          distribution: log_uniform
          why: "paper 3.3e5 Pa without a source we could trace; a decade either side"
        cytoplasm_g:
          key: materials.cytoplasm.shear_modulus_Pa
          range: [12.5, 340.0]
          distribution: log_uniform
          why: "paper 170 Pa; from the 12.5 Pa the paper's flat shear force implies (study flat_shear_cytoplasm_modulus) to twice the paper's"
        cytoplasm_k_over_g:
          key: materials.cytoplasm.bulk_modulus_Pa
          ratio_to: materials.cytoplasm.shear_modulus_Pa
          range: [2.2, 50.0]
          distribution: log_uniform
          why: "paper K/G = 16.3 (Poisson's ratio 0.47); K/G 2.2-50 is Poisson's ratio 0.30-0.49, the span cell measurements report"
        nucleus_g:
          key: [materials.nucleus.shear_modulus_Pa, materials.nucleus.bulk_modulus_Pa]
          times: [0.5, 2.0]
          distribution: log_uniform
          why: "paper 1700 Pa, 10x the cytoplasm; halved to doubled with its K/G kept"
        af_prestrain:
          key: materials.actin_filament.prestrain
          range: [-0.30, -0.10]
          why: "paper -0.24 'experimentally measured'; its measured spread is not given"
        if_waviness:
          key: materials.intermediate_filament.prestrain
          range: [0.05, 0.35]
          why: "paper 0.20 slack ('wavy'); from nearly straight to 35%"
        fa_latitude:
          key: topology.sphere_fa_latitude_deg
          range: [15.0, 40.0]
          why: "our choice atan(1/2) = 26.6 deg (the paper's Figure 2 gives no angle); 15-40 deg keeps both FA hexagons away from the plates and the pipettes"
        mt_turn_fraction:
          key: topology.mt_turn_fraction
          range: [0.5, 1.0]
          why: "our choice 0.75 (the paper: MTs 'curved' round the nucleus); from half turning to all"
      outputs: &outputs
        tension_force:      {run: suspended/tension/hybrid, quantity: reaction_force_at_max, target: tens_force_max}
        tension_modulus:    {run: suspended/tension/hybrid, quantity: secant_modulus, target: tens_modulus_model}
        tension_no_csk:     {run: suspended/tension/no_CSK, quantity: force_ratio_to_hybrid, target: ko_susp_tens_nocsk}
        tension_no_af:      {run: suspended/tension/no_AF, quantity: force_ratio_to_hybrid, target: ko_susp_tens_noaf}
        compression_no_csk: {run: suspended/compression/no_CSK, quantity: force_ratio_to_hybrid, target: ko_susp_comp_nocsk}
        compression_no_af:  {run: suspended/compression/no_AF, quantity: force_ratio_to_hybrid, target: ko_susp_comp_noaf}
        tension_nucleus:    {run: suspended/tension/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_susp_tens}
        compression_nucleus: {run: suspended/compression/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_susp_comp}
        flat_nucleus:       {run: flat/compression/hybrid, quantity: nucleus_max_eps1, target: nuc_eps1_flat_comp}
        flat_shear_force:   {run: flat/shear/hybrid, quantity: shear_force_pN, target: shear_force_flat}

validation:
  mesh_convergence_study: ""
  compression_as_stretch_study: ""
  modulus_insensitivity_study: ""
