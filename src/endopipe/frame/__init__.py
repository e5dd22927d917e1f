"""The cell frame: the four cell geometries, the cytoskeleton topology (focal adhesions, actin,
intermediate filaments, microtubule routes), the gmsh mesh and its quality checks, and the
frame's summary tables.

A frame is geometry only: it depends on the geometry, topology and mesh keys of the config and
on nothing of the finite-element core (checked by tests/test_layout.py).
"""
