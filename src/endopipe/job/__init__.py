"""One simulation job: the cell model built from a frame and the config's materials, its load
cases (prestress, then compression, tension or shear), the run that writes a run folder, the
run's summary quantities, post-processing and the VTU/PVD state files.
"""
