"""The finite-element core: nodal state and DOF numbering, sparse assembly, linear solvers,
load steps, rigid-plane contact, the Newton solver, materials, strain measures and the element
families (solid, membrane, truss, beam).

It knows no cell, no config and no file layout: a problem reaches it as element sets, load
steps and solver options.  It imports only `endopipe.fem`, `endopipe.names` and
`endopipe.reference_elements` (checked by tests/test_layout.py).
"""
