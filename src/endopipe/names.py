"""The names every layer shares: models, knockout variants, filament families and the region
ids of the meshes and VTU files.  The load cases of each model are the registry's
(`endopipe.job.cases`: one module per case family).

One source for each: the Snakemake rules (``workflow/rules/common.smk``), the config checks,
the solver jobs and the report read them from here.  The module imports nothing (plain tuples
and dicts), so the Snakefile can load it without numpy.
"""
from __future__ import annotations

#: The four cell shapes of the paper (SPEC: geometries).
MODELS = ("suspended", "adherent", "flat", "dome")

#: The intact cell and the knockouts (paper: "every cytoskeletal part knocked out in turn").
VARIANTS = ("hybrid", "no_AF", "no_MT", "no_IF", "no_CSK")

#: Cytoskeletal filament families: actin filaments, actin bundles (the cortex), intermediate
#: filaments, microtubules.
FAMILIES = ("AF", "AB", "IF", "MT")

#: The families each variant removes.
REMOVED_FAMILIES = {
    "hybrid": (),
    "no_AF": ("AF", "AB"),
    "no_MT": ("MT",),
    "no_IF": ("IF",),
    "no_CSK": ("AF", "AB", "MT", "IF"),
}

#: Region ids of mesh cells (gmsh physical volumes, the ``region`` cell data of VTU files).
REGION_IDS = {"cytoplasm": 1, "nucleus": 2, "membrane": 3, "AF": 4, "AB": 5, "IF": 6, "MT": 7}

#: Keys of the config's `topology` section that the load cases read and the cytoskeleton
#: generator does not: they do not shape a frame (topology and mesh), so study points that
#: differ only in them share one.
SOLVE_ONLY_TOPOLOGY_KEYS = ("prestress_order",)
