# Configuration schema of endopipe (JSON Schema draft 2020-12, written in YAML).
#
# Every object forbids unknown keys (a typo is an error, not a silently ignored key), every leaf
# has a description with its unit, a default and bounds.  `endopipe.config.validate_config`
# fills the defaults and turns every violation into one line naming the full key path.  This is
# the only place a default is stated: the code reads configs filled from it (the mesher and the
# cytoskeleton generator fill a partial `mesh` / `topology` section through validate_config too).
# `x-bound-reason` (an annotation ignored by JSON Schema) explains a bound in error messages.
# Units: um, pN, Pa (1 Pa = 1 pN/um^2).  config/README.md documents every key and its source.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: endopipe configuration
description: Models, shapes, materials, meshing and cytoskeleton topology of the endopipe pipeline.
type: object
additionalProperties: false
properties:

  # ------------------------------------------------------------------ results
  results_root:
    description: 'Folder (relative to the workflow) that holds every output of this config: the main tree, studies/, report/, the tables and the final check. config/ci.yaml uses results/ci, so the coarse and the default run never overwrite each other; give each variant config its own.'
    type: string
    pattern: '^[A-Za-z0-9_][A-Za-z0-9_.-]*(/[A-Za-z0-9_][A-Za-z0-9_.-]*)*$'
    default: results

  # ------------------------------------------------------------------ models
  models:
    description: Cell models to build (and later to load); any subset of the paper's four and the monolayer (geometry.monolayer), each at most once.
    type: array
    items:
      type: string
      enum: [suspended, adherent, flat, dome, monolayer]
    uniqueItems: true
    minItems: 1
    default: [suspended, adherent, flat, dome]

  # ------------------------------------------------------------------ geometry
  geometry:
    description: Cell and nucleus shapes (paper, Sections 2.2-2.4); lengths in um.
    type: object
    additionalProperties: false
    properties:
      suspended:
        description: Suspended (spherical) cell with a concentric spherical nucleus (Section 2.2).
        type: object
        additionalProperties: false
        properties:
          cell_diameter_um:
            description: Cell diameter (um).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 7.4
          nucleus_diameter_um:
            description: Nucleus diameter (um); smaller than the cell diameter.
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 3.0
      adherent:
        description: Adherent cell, a spherical cap on the substrate z = 0, with an ellipsoidal nucleus (Section 2.3).
        type: object
        additionalProperties: false
        properties:
          base_diameter_um:
            description: Diameter of the cap's contact circle on the substrate (um).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 20.0
          height_um:
            description: Cap height above the substrate (um); at most the base radius (a cap, not more than a hemisphere).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 8.0
          nucleus_horizontal_axis_um:
            description: Full horizontal axis of the ellipsoidal nucleus (um).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 8.0
          nucleus_height_um:
            description: Full vertical axis (height) of the ellipsoidal nucleus (um).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 4.0
          nucleus_center_height_um:
            description: Height of the nucleus centre above the substrate (um); the paper puts it at half the cell height.
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 4.0
      flat:
        description: Flat cell, a regular hexagonal prism (corner on +x) with an ellipsoidal nucleus (Section 2.4).
        type: object
        additionalProperties: false
        properties:
          edge_um:
            description: Hexagon edge length = circumradius (um); 12.5 um gives a top area of 405.95 um^2.
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 12.5
          thickness_um:
            description: Prism thickness (um).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 0.5
          nucleus_horizontal_axis_um:
            description: Full horizontal axis of the ellipsoidal nucleus (um); below twice the hexagon's inradius.
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 9.0
          nucleus_height_um:
            description: Full vertical axis (height) of the ellipsoidal nucleus (um).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 0.4
          nucleus_bottom_gap_um:
            description: Gap between the cell's bottom face and the nucleus bottom (um); gap + nucleus height < thickness.
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 0.05
      dome:
        description: >-
          Dome cell: the flat cell (same hexagon, thickness and nucleus) with its top raised in the
          centre to t (1 + height_increase p(r)); the paper says only "height increased by 20% in the
          central region" and gives no profile.
        type: object
        additionalProperties: false
        properties:
          height_increase:
            description: Relative rise of the top at the centre, delta (1, dimensionless); 0.2 = 20%.
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.2
          dome_radius_um:
            description: Plan radius R of the raised region (um); between the nucleus horizontal semi-axis and the hexagon's inradius.
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 9.0
          profile:
            description: >-
              Shape p(r) of the raised top (dimensionless); cosine_squared: top height
              t (1 + delta cos^2(pi r / 2R)) for r < R, t beyond (smooth, C1 at r = R).
            type: string
            enum: [cosine_squared]
            default: cosine_squared
      monolayer:
        description: >-
          A monolayer of the paper's flat or dome cells on the hexagonal lattice, joined at their
          lateral faces (the paper's conclusion: "the model can be expanded to a cell population in the
          endothelium layer"; endopipe.frame.monolayer).  Each cell is the cell_shape model with its own
          nucleus, membrane and cytoskeleton.
        type: object
        additionalProperties: false
        properties:
          rings:
            description: Rings of neighbours round the centre cell of the free patch (1) - 1 gives 7 cells, 2 gives 19; the periodic cell (boundary periodic) has none.
            type: integer
            minimum: 1
            maximum: 3
            default: 1
            x-bound-reason: 'a monolayer needs a centre cell and at least one ring of neighbours; 3 rings (37 cells) is already past what two cores solve in an hour at the coarsest mesh'
          cell_shape:
            description: The cell every lattice site holds, the paper's flat or dome model with its geometry section's sizes.
            type: string
            enum: [flat, dome]
            default: flat
          elongation:
            description: 'Aspect ratio of the cells along the flow, x (1): the whole monolayer, nuclei and cytoskeleton included, is mapped by diag(sqrt(e), 1/sqrt(e), 1), which keeps each cell''s area and volume; 1 is the paper''s regular hexagon (Section 2.4: real cells are "elongated in the direction of blood flow" and "the differences cannot be pronounced").'
            type: number
            exclusiveMinimum: 0
            maximum: 4
            default: 1.0
            x-bound-reason: 'an aspect ratio above 4 makes the tetrahedra of the coarse cell mesh 4 times longer than wide; the elongated endothelial cells of arteries reach about 2-3'
          junction:
            description: 'How neighbouring cells are joined at their shared lateral faces: tied = the two faces share their nodes (perfect adhesion); springs = zero-length linear springs between the coinciding nodes of the two faces, stiffness per junction area materials.junction, each node''s HRZ share of the face area its weight. Each cell keeps its own membrane on its lateral faces either way.'
            type: string
            enum: [tied, springs]
            default: tied
          boundary:
            description: 'What lies round the cells: periodic = one cell whose opposite lateral faces are tied by the lattice translations, u(X + a) = u(X) + (F - I) a (F the substrate stretch, the identity under pure shear flow), which stands for the interior of a confluent endothelium (endopipe.fem.periodic); free_patch = the centre cell and its rings of neighbours (rings), whose outer lateral faces are free: the border of a wound.  The junction reading joins a periodic cell to its image as it joins neighbours.'
            type: string
            enum: [periodic, free_patch]
            default: periodic

  # ------------------------------------------------------------------ materials
  materials:
    description: Material parameters (paper, Tables 1 and 2); moduli in Pa, sizes in um.
    type: object
    additionalProperties: false
    properties:
      cytoplasm:
        description: Cytoplasm, compressible neo-Hookean solid W = G/2 (I1bar - 3) + K/2 (J - 1)^2.
        type: object
        additionalProperties: false
        properties:
          shear_modulus_Pa:
            description: Initial shear modulus G (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 170.0
          bulk_modulus_Pa:
            description: Initial bulk modulus K (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 2770.0
      nucleus:
        description: Nucleus, compressible neo-Hookean solid (as the cytoplasm).
        type: object
        additionalProperties: false
        properties:
          shear_modulus_Pa:
            description: Initial shear modulus G (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 1700.0
          bulk_modulus_Pa:
            description: Initial bulk modulus K (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 27770.0
      membrane:
        description: Cell membrane, incompressible neo-Hookean membrane on the cell surface (all models).
        type: object
        additionalProperties: false
        properties:
          wrinkling:
            description: 'Tension-field (relaxed) energy for every membrane layer (bool): where the law would put a principal tension below zero the membrane wrinkles and carries none (a layer without bending stiffness cannot carry compression). false = the plain plane-stress incompressible neo-Hookean law, whose compressed states are unstable.'
            type: boolean
            default: true
          shear_modulus_Pa:
            description: Shear modulus G (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 330000.0
          thickness_um:
            description: Layer thickness (um).
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 0.01
      cortex:
        description: Actin cortex, incompressible neo-Hookean membrane under the cell membrane (adherent model only).
        type: object
        additionalProperties: false
        properties:
          shear_modulus_Pa:
            description: Shear modulus G (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 670.0
          thickness_um:
            description: Layer thickness (um).
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 0.2
      junction:
        description: 'Cell-cell junction springs of the monolayer (geometry.monolayer.junction: springs), a cohesive layer of stiffness k per area: traction = k x the jump of the displacement across the junction (1 Pa/um = 1 pN/um^3).  No published value was found for an endothelial junction (the cadherin bond stiffness times the bond density would give one; we found neither in a citable source), so none is assumed: a springs reading must set it.'
        type: object
        additionalProperties: false
        properties:
          normal_stiffness_Pa_per_um:
            description: Stiffness per junction area normal to the junction face (Pa/um); required with the springs reading.
            type: [number, 'null']
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: null
          tangential_stiffness_Pa_per_um:
            description: Stiffness per junction area along the junction face (Pa/um); null = the normal stiffness.
            type: [number, 'null']
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: null
      microtubule:
        description: Microtubules, initially curved hollow beams (axial, bending, torsion), no prestrain.
        type: object
        additionalProperties: false
        properties:
          youngs_modulus_Pa:
            description: Young's modulus E (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 1.2e+9
          poisson_ratio:
            description: Poisson's ratio nu (1, dimensionless); sets the torsional stiffness G = E / (2 (1 + nu)).
            type: number
            exclusiveMinimum: -1
            exclusiveMaximum: 0.5
            x-bound-reason: an isotropic elastic solid needs -1 < nu < 0.5
            default: 0.3
          outer_diameter_um:
            description: Outer diameter of the tube (um).
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.025
          inner_diameter_um:
            description: Inner diameter of the tube (um); 0 makes a solid rod; below the outer diameter.
            type: number
            minimum: 0
            maximum: 10
            default: 0.017
      actin_filament:
        description: Actin filaments (suspended, flat, dome), prestrained tension-only trusses, N = E A (eps - eps0) if positive.
        type: object
        additionalProperties: false
        properties:
          youngs_modulus_Pa:
            description: Young's modulus E (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 2.2e+9
          diameter_um:
            description: Diameter of the solid cross-section (um).
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.0045
          prestrain:
            description: Prestrain eps0 (1, dimensionless); negative = tension at the meshed length (prestress).
            type: number
            exclusiveMinimum: -1
            maximum: 1
            x-bound-reason: a prestrain of -100% or less is not a strain
            default: -0.24
      intermediate_filament:
        description: Intermediate filaments, tension-only trusses; a positive prestrain models their waviness (slack until stretched by eps0).
        type: object
        additionalProperties: false
        properties:
          youngs_modulus_Pa:
            description: Young's modulus E (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 2.0e+9
          diameter_um:
            description: Diameter of the solid cross-section (um).
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.010
          prestrain:
            description: Prestrain eps0 (1, dimensionless); positive = slack until the strain exceeds eps0.
            type: number
            exclusiveMinimum: -1
            maximum: 1
            x-bound-reason: a prestrain of -100% or less is not a strain
            default: 0.20
      actin_bundle:
        description: Actin bundles (adherent model, in place of the actin filaments), prestrained tension-only trusses.
        type: object
        additionalProperties: false
        properties:
          youngs_modulus_Pa:
            description: Young's modulus E (Pa).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 340000.0
          diameter_um:
            description: Diameter of the solid cross-section (um).
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.25
          prestrain:
            description: Prestrain eps0 (1, dimensionless); negative = tension at the meshed length (prestress).
            type: number
            exclusiveMinimum: -1
            maximum: 1
            x-bound-reason: a prestrain of -100% or less is not a strain
            default: -0.24

  # ------------------------------------------------------------------ mesh (begin)
  # Owned by the mesh module: add its keys inside this block.
  mesh:
    description: Finite-element meshes of the cell and nucleus (gmsh).
    type: object
    additionalProperties: false
    properties:
      order:
        description: Polynomial order of the tetrahedra (1, dimensionless); 2 = quadratic (the default, no volumetric locking), 1 = linear (fast, locks).
        type: integer
        enum: [1, 2]
        default: 2
      seed:
        description: Random seed of the mesher (1, dimensionless integer), fixed so a mesh is reproducible.
        type: integer
        minimum: 0
        maximum: 2147483647
        default: 0
      size_factor:
        description: Factor on every element size (1, dimensionless); 0.5 = the paper's halving of the element size, 2 = coarse.
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 1.0
      monolayer_size_factor:
        description: Factor on every element size of the monolayer's cells (1, dimensionless) in place of size_factor; null = size_factor.
        type: [number, 'null']
        exclusiveMinimum: 0
        maximum: 100
        default: null
      curvature_elements:
        description: Elements per 2 pi of the nucleus surface's smaller radius of curvature (1, dimensionless); caps the size on the nucleus of the sphere and cap models so curved mid-edge nodes cannot invert thin neighbours; not scaled by size_factor.
        type: number
        minimum: 4
        maximum: 100
        default: 12
      suspended:
        description: Element sizes of the suspended (sphere) model, before size_factor.
        type: object
        additionalProperties: false
        properties:
          cell_size_um:
            description: Target edge length in the cytoplasm (um).
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 0.5
          nucleus_size_um:
            description: Target edge length in the nucleus (um).
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 0.4
      adherent:
        description: Element sizes of the adherent (cap) model, before size_factor.
        type: object
        additionalProperties: false
        properties:
          cell_size_um:
            description: Target edge length in the cytoplasm (um).
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 1.0
          nucleus_size_um:
            description: Target edge length in the nucleus (um).
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 0.8
      slab:
        description: Element sizes of the flat and dome models, meshed in the z-stretched space z_s = z_stretch z (sizes in that space, i.e. in-plane sizes; through the thickness they are z_stretch times smaller), before size_factor.
        type: object
        additionalProperties: false
        properties:
          cell_size_um:
            description: Target edge length in the cytoplasm (um), in-plane.
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 2.0
          nucleus_size_um:
            description: Target edge length in the nucleus (um), in-plane.
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 1.2
          z_stretch:
            description: Factor s of the stretched space z_s = s z in which the slab is meshed isotropically (1, dimensionless); the tetrahedra are s times finer through the thickness than in plane.
            type: number
            minimum: 1
            maximum: 100
            default: 20
          gap_elements:
            description: Elements across the gaps between the nucleus and the top and bottom faces at every plan radius (1, dimensionless), divided by size_factor (never below 1).
            type: number
            minimum: 1
            maximum: 20
            default: 2
  # ------------------------------------------------------------------ mesh (end)

  # ------------------------------------------------------------------ topology (begin)
  # Owned by the topology module: add its keys inside this block.
  topology:
    description: Cytoskeleton topology (focal adhesions, centrosome, MTs, AFs/ABs, IFs; paper Section 2).
    type: object
    additionalProperties: false
    properties:
      af_nucleus_clearance_um:
        description: >-
          Minimum clearance between an actin filament's (or bundle's) straight segment and the nucleus
          surface (um); pairs of FAs closer than this are not joined (0: only segments entering the
          nucleus are left out).
        type: number
        minimum: 0
        maximum: 100
        default: 0.0
      af_pairs:
        description: >-
          Which FA pairs may carry an AF (suspended, flat, dome): all_pairs = every pair clearing the
          nucleus (the paper's text); layers_and_verticals = pairs within each hexagon of FAs plus the 6
          vertical ones (a reading that gives the paper's 36, not stated in the text).
        type: string
        enum: [all_pairs, layers_and_verticals]
        default: all_pairs
      sphere_fa_latitude_deg:
        description: >-
          Suspended model: latitude theta (deg) of the two hexagons of FAs at -theta and +theta; the
          default atan(1/2) = 26.565 deg makes in-ring and between-ring FA spacings equal. AF count: 54
          for 5-20 deg, 60 for 25-35 deg, 48 for 40-60 deg.
        type: number
        minimum: 1
        maximum: 80
        default: 26.565051177077986
      sphere_load_axis:
        description: >-
          Suspended model: the load axis (plates, pipettes) relative to the FA hexagons, which the
          paper does not give ("The same arrangement was used in the dome and spherical model", after the
          flat prism's two hexagons). normal_to_fa_hexagons = the axis through the hexagons' centres, as
          the prism's thickness direction; along_fa_hexagon_diameter = the cytoskeleton turned so that the
          axis runs along the diameter through two opposite corners, which then sit near the poles where
          the plates and pipettes act.
        type: string
        enum: [normal_to_fa_hexagons, along_fa_hexagon_diameter]
        default: normal_to_fa_hexagons
      sphere_fa_arrangement:
        description: >-
          Suspended model: where the two FA hexagons sit. latitude = at -/+ sphere_fa_latitude_deg;
          prism_proportions = "the same arrangement" as the flat prism in its proportions, at
          -/+ atan((thickness / 2) / edge) of geometry.flat (1.146 deg), close to the equator.
        type: string
        enum: [latitude, prism_proportions]
        default: latitude
      adherent_fa_height_fraction:
        description: >-
          Adherent model: height of the ring of 12 FAs on the cap, as a fraction of the cell height (1,
          dimensionless); 0.2 puts it 1.6 um above the substrate, at 95% of the base radius (the cell
          periphery).
        type: number
        minimum: 0.01
        maximum: 0.99
        default: 0.2
      adherent_fa_azimuth_offset_deg:
        description: >-
          Adherent model: azimuth (deg) of the first FA of the ring (the others every 30 deg); 15 makes
          FAs mirror pairs across the yz plane, so bundles run exactly along x.
        type: number
        minimum: 0
        maximum: 360
        default: 15.0
      ab_max_angle_to_x_deg:
        description: >-
          Adherent model: largest angle (deg) between an actin bundle's chord and the x axis (the
          'longitudinal direction'); FA pairs within it that clear the nucleus get an AB.
        type: number
        minimum: 0
        maximum: 90
        default: 10.0
      centrosome_offset_um:
        description: >-
          Gap (um) between the nucleus surface and the centrosome, measured horizontally at the nucleus's
          equatorial height; the centrosome must stay inside the cell.
        type: number
        minimum: 0.01
        maximum: 100
        default: 0.5
      centrosome_azimuth_deg:
        description: >-
          Azimuth (deg) of the centrosome around the nucleus; 30 places it between two FA azimuths so that
          no FA lies exactly behind the nucleus.
        type: number
        minimum: 0
        maximum: 360
        default: 30.0
      mt_element:
        description: >-
          How an MT is meshed: beam_chain = mt_elements_per_filament corotational beams along the
          route (it can buckle between its nodes); single_beam = one straight corotational beam from
          the centrosome to the FA, as a linear BEAM188 element behaves (no buckling mode between its
          nodes; the route keys are then unused and the element may pass through the nucleus, which
          it does not touch).
        type: string
        enum: [beam_chain, single_beam]
        default: beam_chain
      mt_route:
        description: >-
          Route of a beam_chain MT: spiral = round the nucleus's vertical axis (mt_turn_fraction);
          shortest_clear = straight where the chord keeps 2 x mt_nucleus_clearance_um from the nucleus,
          else the tangent-arc-tangent path round a spherical nucleus (the shortest path); on a
          non-spherical nucleus an MT whose chord does not clear it keeps the spiral. The
          mt_min_sagitta_ratio bow is added to both.
        type: string
        enum: [spiral, shortest_clear]
        default: spiral
      prestress_order:
        description: >-
          When the MTs and IFs join the AF/AB prestress step: together = present through it (they help
          balance the prestress); actin_first = attached after it, stress-free in the prestressed state
          (their nodes carried along with the cell). Read by the load cases, not by the generator.
        type: string
        enum: [together, actin_first]
        default: together
      mt_elements_per_filament:
        description: >-
          Number of straight beam elements per microtubule (1, count).
        type: integer
        minimum: 2
        maximum: 100
        default: 8
      mt_turn_fraction:
        description: >-
          Fraction of an MT's length (1, dimensionless) over which it turns round the nucleus's vertical
          axis; the rest runs radially into its FA (keeps MTs inside the hexagon near its corners).
        type: number
        minimum: 0.1
        maximum: 1
        default: 0.75
      mt_min_sagitta_ratio:
        description: >-
          Smallest initial curvature of an MT: its sagitta (largest distance of its nodes from the
          centrosome-FA chord) over the chord length (1, dimensionless); a horizontal bow is added where
          the route round the nucleus is straighter.
        type: number
        minimum: 0
        maximum: 0.3
        default: 0.05
      mt_nucleus_clearance_um:
        description: >-
          Smallest allowed distance (um) between any MT element and the nucleus; a violation is an error
          naming the MT.
        type: number
        minimum: 0
        maximum: 100
        default: 0.05
      if_per_fa:
        description: >-
          Number of intermediate filaments from each FA tangent to the nucleus (1, count); the paper: at
          least two.
        type: integer
        minimum: 1
        maximum: 12
        default: 2
      if_circle_phase_deg:
        description: >-
          Angle (deg) on the circle of tangent points (nucleus unit-sphere space) of the first IF anchor
          of each FA, from the horizontal direction perpendicular to the FA's direction; the others follow
          every 360/if_per_fa deg. 45 keeps anchors of FAs above one another apart on the thin nucleus.
        type: number
        minimum: 0
        maximum: 360
        default: 45.0
      if_min_anchor_spacing_um:
        description: >-
          Smallest allowed distance (um) between two IF anchor nodes on the nucleus (they become mesh
          nodes); a violation is an error.
        type: number
        minimum: 0
        maximum: 100
        default: 0.2
  # ------------------------------------------------------------------ topology (end)

  # ------------------------------------------------------------------ cases and solver
  cases:
    description: Load cases per model (paper Sections 2.2-2.4; SPEC Load cases). Every case starts with the prestress step.
    type: object
    additionalProperties: false
    properties:
      suspended:
        description: Suspended (spherical) cell.
        type: object
        additionalProperties: false
        properties: {}  # its cases: endopipe.job.cases (each case module's <module>.schema.yaml)
      adherent:
        description: Adherent (cap) cell.
        type: object
        additionalProperties: false
        properties: {}  # its cases: endopipe.job.cases (each case module's <module>.schema.yaml)
      flat:
        description: Flat hexagonal cell.
        type: object
        additionalProperties: false
        properties: {}  # its cases: endopipe.job.cases (each case module's <module>.schema.yaml)
      dome:
        description: Dome cell.
        type: object
        additionalProperties: false
        properties: {}  # its cases: endopipe.job.cases (each case module's <module>.schema.yaml)
      monolayer:
        description: The monolayer of flat or dome cells (geometry.monolayer).
        type: object
        additionalProperties: false
        properties: {}  # its cases: endopipe.job.cases (each case module's <module>.schema.yaml)
  solver:
    description: Newton-Raphson solver settings (docs/solver.md).
    type: object
    additionalProperties: false
    properties:
      linear_solver:
        description: 'Sparse direct solver: pardiso (MKL, symmetric indefinite), pardiso-krylov (GMRES preconditioned by the last PARDISO factorisation, factorising only when GMRES misses 1e-4 in 12 iterations), pardiso-reuse (the same, reusing the last factorisation as a CGS preconditioner and factorising only when that fails), pardiso-single (the default: the factorisation in single precision, the solution refined in double precision to 1e-12 of the right-hand side, or factorised again in double precision where refinement stalls; the same iterates as pardiso, an iteration 1.5-1.9x faster at the paper''s density), pardiso-single-reuse (pardiso-single, but a solve first runs GMRES on the last single-precision factor to the same 1e-12 and factorises only when that would miss; the same iterates; 0.63 of the linear-solve work on the continuum sphere, no gain on the cell models, benchmarks/RESULTS.md section 9), pardiso-unsymmetric, superlu (scipy; slow above ~50k DOFs).'
        type: string
        enum:
        - pardiso
        - pardiso-krylov
        - pardiso-reuse
        - pardiso-single
        - pardiso-single-reuse
        - pardiso-unsymmetric
        - superlu
        default: pardiso-single
      linear_forcing:
        description: 'Inexact Newton (Dembo, Eisenstat and Steihaug 1982). 0: every Newton direction is solved to the linear solver''s full accuracy (1e-12 of the right-hand side for pardiso-single). eta > 0 (0.1, the default): only to ||K du + R|| <= eta ||b||, but never more accurately than a tenth of the Newton tolerance needs and never less than 0.1 ||b||; pardiso-single then stops its refinement there, pardiso-single-reuse and pardiso-krylov their GMRES, the direct solvers ignore it. Newton''s residual test is unchanged, so a run converges to the same tolerance; at 0.1 the paper-density cells take the same Newton iterations (the tension 239 instead of 243), their linear solves 10-15% shorter, and the paper''s quantities equal to 4e-8 (benchmarks/RESULTS.md, sections 14 and 19).'
        type: number
        minimum: 0
        maximum: 0.5
        default: 0.1
      correction_estimate:
        description: 'An iterate whose residual meets residual_rtol but whose last correction was larger than increment_rtol allows. false (the default): Newton takes one more iteration. true: it is converged if the next correction, estimated with the last factorisation (one triangular solve, no new factorisation: the simplified Newton correction), meets increment_rtol. Only with pardiso-single and pardiso-single-reuse (the others never estimate); the converged states move within the tolerances (benchmarks/RESULTS.md, section 14).'
        type: boolean
        default: false
      residual_rtol:
        description: 'Convergence: norm of the free residual relative to the reaction/load/internal-force scale (1).'
        type: number
        default: 1.0e-06
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      increment_rtol:
        description: 'Convergence: norm of the Newton correction relative to the displacement norm (1).'
        type: number
        default: 1.0e-06
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      mt_stabilization_pN_per_um:
        description: 'Pseudo-viscous stabilisation of the microtubule network (pN/um): a force c (u - u at the increment start) on the centrosome and the MT inner nodes, which are held by nothing but the slender, buckling MTs (EI = 18 pN um^2 against nN prestress). It vanishes as increments shrink; its largest value is logged per increment and written to the summary. 0 = off.'
        type: number
        minimum: 0
        maximum: 1000
        default: 1.0
      sphere_tilt_stabilization_pN_per_um:
        description: 'Pseudo-viscous force c (u - u at the increment start) on the top pole node (x, y) of the suspended cell between plates or pipettes (pN/um): the tilts have no stiffness while the plates touch only the poles, and a pin there would over-constrain the cell. It vanishes as increments shrink and is summarised with the MT stabilisation; equal to mt_stabilization_pN_per_um (one constant) or 0 = off.'
        type: number
        minimum: 0
        maximum: 1000
        default: 1.0
      truss_slack_smoothing_strain:
        description: 'Width delta of the elastic-strain band over which the tension-only trusses'' kink at the slack point is rounded (C1), so that Newton does not chatter on trusses at their slack point (1). The force differs from the exact law by at most EA delta / 2 (AF 1.75 pN, IF 7.9 pN, AB 0.8 pN at 1e-4). 0 = the exact law.'
        type: number
        minimum: 0
        maximum: 0.01
        default: 1.0e-4
      max_iterations:
        description: Newton iterations per increment before a cut-back (1).
        type: integer
        default: 25
        minimum: 1
        maximum: 1000
      easy_iterations:
        description: 'Increment control: an increment that converged in at most this many Newton iterations per contact set (each active-set pass and each contact change inside Newton starts a new set) makes the next one increment_growth times larger, up to max_increment_factor / n_increments (4, the default; the Newton floor of the cell models is 4-5, so at their default the increments rarely grow: benchmarks/RESULTS.md, section 19).'
        type: integer
        default: 4
        minimum: 1
        maximum: 1000
      hard_iterations:
        description: 'Increment control: an increment that took at least this many Newton iterations per contact set makes the next one 1 / increment_growth times smaller, before a cut-back is needed; must exceed easy_iterations. 0 (the default) = off.'
        type: integer
        default: 0
        minimum: 0
        maximum: 1000
      increment_growth:
        description: 'Increment control: the factor an increment grows by after an easy one (and shrinks by after a hard one: easy_iterations, hard_iterations) (1.5, the default; 1 = fixed increments but for cut-backs).'
        type: number
        default: 1.5
        minimum: 1
        maximum: 10
      grow_after_bonding:
        description: 'Increment control: whether an increment in which nodes were tied to a bonded plate may grow the next one (true, the default). false: where a node is tied depends on the increments (a bonded contact is history-dependent), so a bonded zone that spreads (the suspended cell between bonded plates, the pipettes while they bond) keeps its increments; frictionless plates are not affected (benchmarks/RESULTS.md, section 19).'
        type: boolean
        default: true
      max_increment_factor:
        description: 'Increment control: the largest increment of a load step, this many times its nominal 1 / n_increments (2, the default), so that at most n_increments / max_increment_factor increments make the step when every one is easy.'
        type: number
        default: 2.0
        minimum: 1
        maximum: 100
      contact_releases_per_increment:
        description: 'How often a node that joined a rigid plate''s active set in an increment may be released again in it (1, the default). 0 never: then an intermediate Newton iterate that pushes a node through the plate leaves it stuck with a small pulling force (up to ~1% of the plate force mid-range on the continuum sphere; 0.03% at 50%; 16-81 pN on the CI spheres). With 1 no node pulls and the plate forces agree with felupe''s to 1e-4; with contact_update in_newton it costs 9% more iterations than 0 with passes on the CI contact jobs (benchmarks/RESULTS.md, section 7).'
        type: integer
        default: 1
        minimum: 0
        maximum: 10
      contact_pass_rtol:
        description: 'Residual rtol of the contact active-set passes that still change the set (1); once a pass leaves the set unchanged, Newton converges to residual_rtol with it. Equal to residual_rtol (the default) = off; 1e-3 cut the iterations of the continuum sphere by 30%.'
        type: number
        default: 1.0e-06
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      contact:
        description: 'How frictionless rigid plates (the suspended and adherent compressions) keep nodes out. active_set (the default): a node that penetrates joins the plate''s active set and its displacement along the plate normal is prescribed to follow the plate; released when the plate would pull (contact_releases_per_increment, contact_update). penalty: a node at penetration g > 0 is pushed back by a force k g along the normal, k = contact_penalty_pN_per_um; no active-set passes or releases (a semi-smooth Newton step where a node touches), and no node can pull, at the price of a penetration of its contact force / k, k from contact_penalty_factor (reported per increment as contact_penetration_max_um). augmented_lagrangian: the same spring, with each node''s force kept as a multiplier and the pass repeated until the multipliers settle to contact_penetration_tol_um (Uzawa), so the penetration goes to that tolerance. Held and bonded plates stay active sets either way. Opt-in: on the continuum sphere the penalty takes about two thirds of the active set''s Newton iterations; on the CI cell compressions 11% fewer iterations but 31% more factorisations and more time (docs/solver.md, "Contact: penalty and augmented Lagrangian").'
        type: string
        enum:
        - active_set
        - penalty
        - augmented_lagrangian
        default: active_set
      contact_penalty_factor:
        description: 'Penalty of solver.contact penalty and augmented_lagrangian: each plate''s spring k (pN/um per node) is this factor times the mean normal diagonal stiffness of its candidate nodes in the tangent where the load step starts (felupe''s scaling of its rigid-plane contact), so it follows mesh and materials. A node pressed with force F stands F / k inside the plate with penalty; larger factors are more accurate and stiffer for Newton.'
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e+6
        default: 100.0
      contact_penalty_smoothing_um:
        description: 'Width w (um) over which solver.contact penalty rounds its kink at the plate (C1): the force is k (p + w/2)^2 / (2 w) for penetrations |p| < w/2, so a node touching the plate (p = 0) is pushed with k w / 8 and Newton does not chatter on nodes at the edge of the contact zone. 0 = the sharp law k max(p, 0).'
        type: number
        minimum: 0
        maximum: 0.1
        default: 0.0
      contact_penetration_tol_um:
        description: 'solver.contact augmented_lagrangian: passes update the multipliers (each node''s force) until none changes by more than the penalty k times this (um), the penetration left.'
        type: number
        exclusiveMinimum: 0
        maximum: 1.0
        default: 1.0e-4
      contact_update:
        description: 'When the contact active set releases the nodes a frictionless plate pulls (nodes that penetrate join it after every Newton iterate either way). passes: after a converged Newton pass, which then starts a new pass. in_newton (the default): also at a Newton iterate whose free residual is at most 1e-3 of the force scale of the convergence test, and Newton goes on with the new set in the same pass; such a release is undone, without using up contact_releases_per_increment, if the node comes back through the plate before the pass converges; at most 10 such changes per increment, then passes; the converged pass is checked as with passes, so both end on the same contact conditions. On the CI contact jobs 23% fewer Newton iterations (41% with contact_releases_per_increment 1, then with no node pulling), as many as contact_pass_rtol 1e-3; other increments, so contact results move within the load-step sensitivity (benchmarks/RESULTS.md section 7).'
        type: string
        enum:
        - passes
        - in_newton
        default: in_newton
      contact_update_on_cycle:
        description: 'With contact_update in_newton: what happens when a change inside Newton would leave a contact set that an earlier change of the same increment already left (the set cycles: a node released while the plate pulls on it comes back through the plate, is activated again and pulls again). cap (the default): the changes go on until the 10 per increment are used up, then passes. passes: no such change is made, Newton converges with the set as it is and the increment goes on with passes from there, as at the cap, without the repeated rounds of the cycle in between (docs/solver.md, "Contact changes inside Newton").'
        type: string
        enum:
        - cap
        - passes
        default: cap
      contact_update_rtol:
        description: 'With contact_update in_newton: a Newton iterate may change the contact set when its free residual is at most this times the force scale F_ref of the convergence test (1e-3, the default). 1e-2 cut the CI contact jobs'' iterations by 11% but left the hybrid sphere''s final plate force 1.3% off, its free residual then as large as a node''s reaction; 1e-4 hit the cap of changes (benchmarks/RESULTS.md section 7; docs/solver.md, "Contact: active set and anti-cycling").'
        type: number
        default: 1.0e-03
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      contact_update_max_in_newton:
        description: 'With contact_update in_newton: at most this many contact-set changes inside Newton per increment (10, the default); after them the increment goes on with passes (0: none inside Newton).'
        type: integer
        default: 10
        minimum: 0
        maximum: 1000
      contact_status_rounds:
        description: 'contact penalty or augmented_lagrangian: when the line search finds no better state along a Newton direction, the direction is solved again with the contact status its full step predicts, at most this many times (10, the default; 0 = off). Without it the CI suspended cells with actin failed at their snap (docs/solver.md, "Contact: penalty and augmented Lagrangian").'
        type: integer
        default: 10
        minimum: 0
        maximum: 100
      predictor:
        description: 'Where Newton starts each increment. none (the default): at the last converged state; the prescribed increment is imposed on the constrained DOFs in the first iteration. secant: at that state extrapolated along the load step''s last converged increment, u + (dlam / dlam_prev) (u - u_prev) with rotations composed alike, if no element inverts there. Only the first iterate changes, not the equations an increment solves (docs/solver.md, "Predictor").'
        type: string
        enum:
        - none
        - secant
        default: none

  # ------------------------------------------------------------------ output
  output:
    description: What each run folder holds besides the tables (README, "Results"); changes no result.
    type: object
    additionalProperties: false
    properties:
      state_series:
        description: 'Write every converged increment as states/increment_NNNN.vtu with states.pvd, the ParaView time series (displacement, stresses, reactions, contact forces), beside prestressed.vtu and final.vtu (bool). false = only those two.'
        type: boolean
        default: true

  # ------------------------------------------------------------------ resources
  resources:
    description: What the jobs ask a cluster's scheduler for (README, "Reruns, interruptions, a cluster"); changes no result and reruns no job.
    type: object
    additionalProperties: false
    properties:
      runtime_scale:
        description: 'Multiplies each solve''s runtime estimate (minutes, endopipe.config.job_estimates: twice the slowest run measured on two cores, one job per core) in its runtime resource, which a cluster executor makes the job''s time limit (SLURM: sbatch -t, ceil(runtime_scale x estimate) + 2 min). Raise it on slower or more crowded nodes, or after a run was stopped at its time limit; 1 = the estimates as measured.'
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 1.0
        x-bound-reason: it scales a time limit, a positive number of minutes


  # ------------------------------------------------------------------ studies
  studies:
    description: 'Named parameter studies (config/README.md, "Studies"): each reruns chosen (model, case, variant) jobs with a set of overrides and, optionally, a sweep of one config key over a list of values or named points (each a set of overrides); every point is an ordinary job of the workflow under results/studies/{name}/{point}/.'
    type: object
    additionalProperties: false
    x-name-pattern: lowercase letters, digits and _, starting with a letter
    patternProperties:
      "^[a-z][a-z0-9_]*$":
        description: One study.
        type: object
        additionalProperties: false
        properties:
          description:
            description: What the study shows (a sentence for the report).
            type: string
            default: ""
          enabled:
            description: Run this study (bool).
            type: boolean
            default: true
          runs:
            description: 'Jobs of every point, as model/case/variant (e.g. suspended/tension/hybrid); required unless the study is disabled. A dome/shear job also runs the flat/shear/hybrid job of the same point, whose force it applies.'
            type: array
            default: []
            uniqueItems: true
            items:
              type: string
              pattern: "^(suspended|adherent|flat|dome|monolayer)/[a-z][a-z_]*/(hybrid|no_AF|no_MT|no_IF|no_CSK)$"
              x-pattern-reason: model/case/variant with model in suspended, adherent, flat, dome, monolayer; case a case of that model (cases.<model>); variant in hybrid, no_AF, no_MT, no_IF, no_CSK
          overrides:
            description: 'Config values every point changes, as dotted key paths, e.g. {mesh.size_factor: 2.0}; each key must be a setting of this schema (not of studies or validation).'
            type: object
            x-free-mapping: dotted config key paths
            default: {}
          sweep:
            description: 'One config key (dotted path) and the values it takes, one point each, e.g. {key: materials.actin_filament.prestrain, values: [0, -0.12, -0.24]}.'
            type: object
            additionalProperties: false
            required: [key, values]
            properties:
              key:
                description: Dotted path of the swept config key.
                type: string
                default: ""
              values:
                description: Values of the swept key, one study point each (at least one; unique).
                type: array
                minItems: 1
                uniqueItems: true
                default: []
          points:
            description: 'Named points instead of a sweep (not with sweep): point name -> overrides of that point as dotted key paths (several keys at once, checked like overrides; a point''s key wins over the same key in overrides), e.g. {default: {}, turned_axis: {topology.sphere_load_axis: along_fa_hexagon_diameter}}; {} = no points; each point''s folder is results/studies/{study}/{point}/.'
            type: object
            additionalProperties: false
            x-name-pattern: letters, digits, _, ., + and -, starting with a letter, digit or _ (a folder name)
            patternProperties:
              "^[A-Za-z0-9_][A-Za-z0-9_.+-]*$":
                description: One point's overrides (dotted config key paths; {} = the study's overrides alone).
                type: object
                x-free-mapping: dotted config key paths
                default: {}
            default: {}
          sensitivity:
            description: 'A global sensitivity study (not with sweep or points): its points are sampled by SALib from the ranges of `parameters`, sample_0000, sample_0001, ..., each an ordinary study point; `outputs` are analysed by Morris elementary effects or Sobol'' indices (config/README.md, "Sensitivity studies"; endopipe.config.sensitivity).'
            type: object
            additionalProperties: false
            required: [method, samples, parameters, outputs]
            properties:
              method:
                description: 'morris = elementary effects (mu*, sigma; samples x (k + 1) points), sobol = Saltelli sampling with first-order and total Sobol'' indices (samples x (k + 2) points).'
                type: string
                enum: [morris, sobol]
                default: morris
              samples:
                description: 'morris: the number of trajectories r; sobol: the base sample N (a power of 2).'
                type: integer
                minimum: 2
                default: 4
              levels:
                description: Morris's grid levels p (even); unused by sobol.
                type: integer
                minimum: 2
                default: 4
              seed:
                description: Seed of the sampling and of the bootstrap (the same config gives the same points and intervals).
                type: integer
                minimum: 0
                default: 0
              confidence_level:
                description: Level of the bootstrap confidence intervals of mu* and of S1, ST (1).
                type: number
                exclusiveMinimum: 0
                exclusiveMaximum: 1
                default: 0.95
              resamples:
                description: Bootstrap resamples of the confidence intervals.
                type: integer
                minimum: 10
                default: 1000
              parameters:
                description: 'Parameter name -> {key, range or times, distribution[, ratio_to]}: the config key(s) it sets and the range it is sampled over.'
                type: object
                minProperties: 1
                additionalProperties: false
                x-name-pattern: lowercase letters, digits and _, starting with a letter
                patternProperties:
                  "^[a-z][a-z0-9_]*$":
                    description: One sampled parameter.
                    type: object
                    additionalProperties: false
                    required: [key]
                    properties:
                      key:
                        description: 'The dotted config key it sets, or a list of keys scaled together by one factor (with times), e.g. [materials.nucleus.shear_modulus_Pa, materials.nucleus.bulk_modulus_Pa].'
                        type: [string, array]
                        items:
                          type: string
                        minItems: 1
                      range:
                        description: '[lo, hi] of the value itself (not with times).'
                        type: array
                        items:
                          type: number
                        minItems: 2
                        maxItems: 2
                      times:
                        description: '[lo, hi] of a factor of the main config''s value of each key, as a study''s {times: f} (not with range).'
                        type: array
                        items:
                          type: number
                        minItems: 2
                        maxItems: 2
                      distribution:
                        description: 'uniform or log_uniform (lo > 0) over the range.'
                        type: string
                        enum: [uniform, log_uniform]
                        default: uniform
                      ratio_to:
                        description: 'The value sampled is key / this key in the same point (e.g. the cytoplasm''s K/G: key materials.cytoplasm.bulk_modulus_Pa, ratio_to materials.cytoplasm.shear_modulus_Pa).'
                        type: string
                      why:
                        description: The range's source or argument (config/README.md, "Sensitivity studies").
                        type: string
                        default: ""
              outputs:
                description: 'Output name -> {run, quantity[, target]}: a summary quantity of one of the study''s runs; force_ratio_to_hybrid needs the run''s hybrid partner in runs.'
                type: object
                minProperties: 1
                additionalProperties: false
                x-name-pattern: lowercase letters, digits and _, starting with a letter
                patternProperties:
                  "^[a-z][a-z0-9_]*$":
                    description: One analysed output.
                    type: object
                    additionalProperties: false
                    required: [run, quantity]
                    properties:
                      run:
                        description: model/case/variant, one of the study's runs.
                        type: string
                        pattern: "^(suspended|adherent|flat|dome|monolayer)/[a-z][a-z_]*/(hybrid|no_AF|no_MT|no_IF|no_CSK)$"
                        x-pattern-reason: model/case/variant with model in suspended, adherent, flat, dome, monolayer; case a case of that model (cases.<model>); variant in hybrid, no_AF, no_MT, no_IF, no_CSK
                      quantity:
                        description: A quantity of the run in its tree's summary.csv (docs/outputs.md).
                        type: string
                      target:
                        description: 'The id of the paper''s number it stands for (src/endopipe/data/paper_targets.csv): the report sets the sampled range beside it.'
                        type: string
                        default: ""
          quantities:
            description: Quantities of results/summary.csv plotted against the swept value (empty = a standard set).
            type: array
            items:
              type: string
            uniqueItems: true
            default: []

  # ------------------------------------------------------------------ validation
  validation:
    description: 'Reproduction check (results/validation.csv): tolerances against the paper''s numbers and which verdicts must agree for the pipeline to pass.'
    type: object
    additionalProperties: false
    properties:
      tolerances:
        description: 'Tolerance per target id of the paper targets (src/endopipe/data/paper_targets.csv) or check id: {relative: r} or {absolute: a} and a reason. Targets not listed take default_relative_tolerance.'
        type: object
        additionalProperties: false
        x-name-pattern: a target id of src/endopipe/data/paper_targets.csv
        patternProperties:
          "^[a-z0-9_]+$":
            description: Tolerance of one target.
            type: object
            additionalProperties: false
            required: [reason]
            properties:
              relative:
                description: Relative tolerance |ours - paper| / |paper| (1).
                type: number
                exclusiveMinimum: 0
                maximum: 10
                default: 0.1
              absolute:
                description: Absolute tolerance, in the target's unit; used instead of relative when given.
                type: number
                exclusiveMinimum: 0
                default: 1.0
              reason:
                description: Why this tolerance (shown in results/validation.csv).
                type: string
                default: ""
        default: {}
      default_relative_tolerance:
        description: Relative tolerance of targets without their own entry (1).
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.1
      several_times_factor:
        description: 'How many times stiffer "several times stiffer" means for the qualitative check flat vs adherent compression (paper Section 3.4; our reading) (1).'
        type: number
        minimum: 1
        maximum: 100
        default: 2.0
      mesh_convergence_study:
        description: 'The study whose sweep of mesh.size_factor gives the mesh-convergence rows (paper Section 2.5: halving the element size changed nucleus strains by 3-4%); "" = none.'
        type: string
        default: mesh_convergence
      compression_as_stretch_study:
        description: 'The study that pairs each flat biaxial run with the flat compression to the same incompressible thickness strain (cases.flat.compression.compression_from_biaxial: true), for the paper''s "compression (in radial direction) represents an approximate equivalent of biaxial tension" (Discussion); "" = none.'
        type: string
        default: compression_as_stretch
      modulus_insensitivity_study:
        description: 'The study with points default, moduli_x0.5, moduli_x2 (cytoplasm and nucleus moduli scaled together) and nucleus_ratio_x0.5, nucleus_ratio_x2 (the nucleus''s alone) of a biaxial run, for the claim that under a prescribed substrate stretch the shape hardly depends on the absolute modulus but on the nucleus/cytoplasm ratio (EURASIP J. Adv. Signal Process. 2010, 616091); "" = none.'
        type: string
        default: biaxial_moduli
      monolayer_elongation_study:
        description: 'The study that runs the monolayer''s shear at elongations 1 and 2 (its first point the reference), for the paper''s "the differences cannot be pronounced" between regular and elongated cells (Section 2.4; row monolayer_elongation_not_pronounced); "" = none.'
        type: string
        default: monolayer_elongation
      monolayer_boundary_study:
        description: 'The study whose points periodic (first, the reference), patch_7 and patch_19 set geometry.monolayer.boundary (and rings), with the monolayer''s shear and biaxial runs and the flat cell''s wall_shear and biaxial: the report''s table of the infinite layer against the 7- and 19-cell patches and the isolated cell (endopipe.results.periodic_comparison); "" = none.'
        type: string
        default: monolayer_boundary
      equivalence_relative_tolerance:
        description: 'Largest |compression - stretch| / |stretch| of the nucleus strains (peak eps1 and eps3) for which flat compression counts as "an approximate equivalent of biaxial tension" (1).'
        type: number
        default: 0.15
        minimum: 0
        maximum: 10
      modulus_relative_tolerance:
        description: 'Largest relative change of a nucleus strain for which the shape "hardly depends" on a modulus factor of 0.5 or 2; the nucleus/cytoplasm ratio must change it by more (1).'
        type: number
        default: 0.1
        minimum: 0
        maximum: 10
      expected_failures:
        description: 'Study runs documented to fail (docs/limitations.md), the one list of them: "study/point" -> {runs: [model/case/variant, ...], reason}. The report, check.txt and the workflow''s last lines name them as expected; a study run that fails and is not listed here fails the final check, as a failed main run does.'
        type: object
        additionalProperties: false
        x-name-pattern: a study point, study/point
        patternProperties:
          "^[A-Za-z0-9_]+/[A-Za-z0-9_.+-]+$":
            description: The runs of one study point that fail, and why.
            type: object
            additionalProperties: false
            required: [runs, reason]
            properties:
              runs:
                description: The point's runs that fail, as model/case/variant.
                type: array
                minItems: 1
                items:
                  type: string
                  pattern: '^[a-z]+/[a-z]+/[A-Za-z_]+$'
                default: []
              reason:
                description: Why the run fails, with where it is documented.
                type: string
                minLength: 1
                default: ""
        default: {}
      required:
        description: 'Ids of validation rows (targets and checks) whose verdict must be "agrees"; any other verdict, a failed main run or a study run that fails and is not in expected_failures makes the final check rule fail after the report is written. Empty = nothing required.'
        type: array
        items:
          type: string
        uniqueItems: true
        default: []
