"""Measures more than one case reports (each case's own live in its module)."""
from __future__ import annotations

import numpy as np

from endopipe.job import post
from endopipe.job.cases.base import Quantity


def cytoplasm_shear_quantities(q, model, state, plane=(0, 2), suffix: str = ""):
    """The cytoplasm's engineering shear strain in `plane` (x-z: the shear's load plane; the
    biaxial case also y-z, its keys ending in `suffix`), put into the quantities `q`."""
    name = "x-z plane of the load" if tuple(plane) == (0, 2) else "xy"[plane[0]] + "-z plane"
    for key, value in post.cytoplasm_shear_strain(model, state, plane=plane).items():
        if np.isscalar(value):
            q.put(key + suffix, value, "1", f"engineering shear strain (angle change) in the {name}")


def cytoplasm_shear_declared(suffix: str = "", plane: str = "x-z") -> tuple:
    """The `Quantity` declarations of `cytoplasm_shear_quantities` with that `suffix`."""
    return (Quantity("cytoplasm_max_shear_strain" + suffix, "1", f"largest |engineering shear strain| in {plane}"),
            Quantity("cytoplasm_shear_strain_p99" + suffix, "1", f"its volume-weighted 99th percentile in {plane}"),
            Quantity("cytoplasm_max_shear_strain_signed" + suffix, "1", f"the largest one with its sign in {plane}"))
