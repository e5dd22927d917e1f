"""Pictures of a run's VTU output for the report (PNG, matplotlib, Agg backend).

The state files are those written by `endopipe.job.vtu.write_state_vtu` (reference coordinates,
point data ``displacement_um``, per-cell ``region`` as `endopipe.names.REGION_IDS`).  Shared
pieces: `state_vtu` (reading a state file), `geometry` (surfaces and sections of its
tetrahedra and triangles), `canvas` (figures, axes, colours, shading, saving).  One module per
picture kind:

- `nucleus`: the nucleus outer surface coloured by a principal logarithmic strain;
- `section`: the cytoplasm's shear strain on the vertical section through the cell centre;
- `overview`: the undeformed cell, its nucleus and its cytoskeleton;
- `network`: the prestressed cytoskeleton beside the undeformed one;
- `run_figures`: the standard set of one run
  (``python -m endopipe.results.pictures.run_figures RUN_DIR OUT_DIR CASE``).

Lengths in um.  The flat and dome cells are 0.5 um thick and 25 um wide: for such slabs the
vertical axis is drawn exaggerated (the factor is written in the title and the z-axis label).
Figures are built on `matplotlib.figure.Figure` with an Agg canvas (no pyplot state), so calls
do not interfere, and the output depends only on the input file.

Quadratic tetrahedra (tetra10) and triangles (triangle6) are drawn with their mid-side nodes:
each face as four sub-triangles, each tetrahedron cut as its eight linear sub-tetrahedra, all
carrying the element's value.
"""
