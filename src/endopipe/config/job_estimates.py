"""Wall-time estimates of the solve jobs, for Snakemake's `runtime` resource (minutes).

A cluster executor turns `runtime` into the job's time limit, so an estimate must not be short.
The base is the slowest knockout variant of each load case measured at the paper's density
(`mesh.size_factor: 1`, quadratic tetrahedra) on two cores, one job per core (docs/performance.md,
"whole pipeline"): suspended compression no_MT 3595 s, suspended tension no_MT 1164 s, adherent
compression about 600 s, flat shear 311 s, dome shear 270 s, flat compression 104 s, dome
biaxial 293 s, flat biaxial 150 s.  Coarser meshes scale it by size_factor^-3.5 (measured: the CI
hybrid sphere compression at size factor 2.5 took 68 s against 1613 s at 1, a ratio of
2.5^-3.46), and the estimate doubles it for margin.
"""
from __future__ import annotations

import math

SLOWEST_RUN_AT_PAPER_DENSITY_MIN = {
    ("suspended", "compression"): 60.0,
    ("suspended", "tension"): 19.5,
    ("adherent", "compression"): 10.0,
    ("flat", "compression"): 2.0,
    ("flat", "shear"): 5.5,
    ("dome", "shear"): 4.5,
    # measured at the paper's density (7%, shared cores): flat hybrid 148 s and no_IF 150 s,
    # dome hybrid 293 s and no_IF 289 s
    ("flat", "biaxial"): 2.5,
    ("dome", "biaxial"): 5.0,
}
MESH_EXPONENT = 3.5
MARGIN = 2.0


def solve_runtime_min(model: str, case: str, size_factor: float) -> int:
    """Minutes to reserve for one solve of `model`/`case` at `mesh.size_factor` (at least 2)."""
    base = SLOWEST_RUN_AT_PAPER_DENSITY_MIN.get((model, case), max(SLOWEST_RUN_AT_PAPER_DENSITY_MIN.values()))
    return max(2, math.ceil(MARGIN * base * float(size_factor) ** -MESH_EXPONENT))


def frame_priority(model: str, size_factor: float) -> int:
    """Snakemake priority of the frame jobs (topology, mesh) of `model` at `mesh.size_factor`:
    one above the longest solve that can read the frame.  Solve priorities are their estimates
    (`solve_runtime_min`) and Snakemake does not pass a job's priority on to the jobs it waits
    for, so without this a study's frame and solves ran before the main suspended mesh, and the
    longest solves started late."""
    return 1 + max(solve_runtime_min(model, case, size_factor) for m, case in SLOWEST_RUN_AT_PAPER_DENSITY_MIN
                   if m == model)
