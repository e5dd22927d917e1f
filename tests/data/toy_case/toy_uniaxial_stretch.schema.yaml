# cases.flat.uniaxial_stretch of the toy case (tests/test_case_modules.py).
flat:
  description: Toy case of the registry test - the slab lifted through its thickness.
  properties:
    variants:
      default: [no_CSK]
    n_increments:
      default: 4
    stretch:
      description: Lift of the top face over the undeformed thickness (1).
      type: number
      default: 0.05
      exclusiveMinimum: 0
      maximum: 0.5
