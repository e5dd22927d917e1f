# Configuration schema of endopipe (JSON Schema draft 2020-12, written in YAML).
#
# Every object forbids unknown keys (a typo is an error, not a silently ignored key), every leaf
# has a description with its unit, a default and bounds.  `endopipe.config.validate_config`
# fills the defaults and turns every violation into one line naming the full key path.
# `x-bound-reason` (an annotation ignored by JSON Schema) explains a bound in error messages.
# Units: um, pN, Pa (1 Pa = 1 pN/um^2).  config/README.md documents every key and its source.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: endopipe configuration
description: Models, shapes, materials, meshing and cytoskeleton topology of the endopipe pipeline.
type: object
additionalProperties: false
properties:

  # ------------------------------------------------------------------ models
  models:
    description: Cell models to build (and later to load); any subset of the four, each at most once.
    type: array
    items:
      type: string
      enum: [suspended, adherent, flat, dome]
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
  # ------------------------------------------------------------------ mesh (end)

  # ------------------------------------------------------------------ topology (begin)
  # Owned by the topology module: add its keys inside this block.
  topology:
    description: Cytoskeleton topology (focal adhesions, centrosome, MTs, AFs/ABs, IFs; paper Section 2).
    type: object
    additionalProperties: false
    properties:
      af_nucleus_clearance_um:
        description: Minimum clearance between an actin filament's straight segment and the nucleus surface (um); pairs of FAs closer than this are not joined.
        type: number
        minimum: 0
        maximum: 100
        default: 0.0
  # ------------------------------------------------------------------ topology (end)
