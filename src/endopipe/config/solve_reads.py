"""The part of a config one solve reads, so that its rerun trigger covers that and nothing else.

A solve of (model, case, variant) reads the materials of the continuum, the membrane and the
cortex and of the filament families its variant keeps (`endopipe.names.REMOVED_FAMILIES`: no_AF
reads no actin material, no_CSK none of the filaments), its own model's load cases, and the
mesh, topology and solver sections.  Its geometry reaches it through its frame's files.  A case
may carry its own solver settings (`cases.<model>.<case>.solver`), merged over the solver section
for its jobs alone (`with_case_solver`).
"""
from __future__ import annotations

from endopipe.names import REMOVED_FAMILIES

#: filament family -> its section of `materials`
FAMILY_MATERIALS = {"AF": "actin_filament", "AB": "actin_bundle", "IF": "intermediate_filament",
                    "MT": "microtubule"}


def solve_reads(cfg: dict, model: str, case: str, variant: str) -> dict:
    """{section: the config a solve of model/case/variant reads of it} (see the module docstring)."""
    removed = {FAMILY_MATERIALS[f] for f in REMOVED_FAMILIES[variant]}
    return {"materials": {k: v for k, v in cfg["materials"].items() if k not in removed},
            "cases": {model: cfg["cases"][model]},
            **{k: cfg[k] for k in ("mesh", "topology", "solver")}}


def case_solver(cfg: dict, model: str, case: str) -> dict:
    """The solver settings a job of model/case runs with: cfg["solver"], with the case's own
    `cases.<model>.<case>.solver` keys over it."""
    return {**cfg["solver"], **(cfg["cases"][model][case].get("solver") or {})}


def with_case_solver(cfg: dict, model: str, case: str) -> dict:
    """`cfg` (a shallow copy) whose solver section is `case_solver`'s, for every part of one job."""
    return {**cfg, "solver": case_solver(cfg, model, case)}
