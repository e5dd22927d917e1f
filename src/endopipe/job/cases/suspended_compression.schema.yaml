# cases.<model>.compression of endopipe.job.cases.suspended_compression (JSON Schema draft 2020-12), per model.
# Each model's case object also has the keys of common.schema.yaml; a key given here too is merged
# over that one (endopipe.job.cases.schema).
suspended:
  description: Compression between two frictionless rigid plates moving in symmetrically (Section 2.2.1).
  properties:
    compression:
      description: 'Final compression: plate travel as a fraction of the undeformed height (1); the paper: 0.5.'
      type: number
      default: 0.5
      exclusiveMinimum: 0
      exclusiveMaximum: 1
    pole_support:
      description: 'How the sphere''s tilts are held between the plates: free (default) = by the plates (bonded: the poles they tie; frictionless or held: the plates and a pseudo-viscous force at the pole, solver.sphere_tilt_stabilization_pN_per_um, so the cell may reorient, and between frictionless plates it rolls over); pinned = the top pole node fixed in x and y besides the centre (x, y) and (R, 0, 0) (y) supports (their reaction is a couple that holds the prestressed cell upright; the nucleus''s peak strain sits at the centre node). With bonded plates the pin falls on the top plate''s bonded pole node: it coincides with the bond and changes nothing.'
      type: string
      enum: [free, pinned]
      default: free
    plate_contact:
      description: 'What a plate does to the nodes it reaches: bonded (default) = tied to the plate in all three directions and never released, the cell adhering to the microplates as to the pipettes in tension (the spin about the load axis held by the (R, 0, 0) node until the plates tie a third node); frictionless = their vertical displacement follows the plate, sliding in plane, released when the plate would pull; held = the same, never released, as the paper prescribes "vertical displacements ... on both top and bottom sides to flatten the area being in contact with the microplates" (Section 2.2.1), so the flattened areas also hold the tilts.'
      type: string
      enum: [bonded, frictionless, held]
      default: bonded
