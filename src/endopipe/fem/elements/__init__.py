"""Element families of the solver, all following one protocol (the `ElementSet` below).

A model is a list of element sets (tetrahedra of one material, membrane triangles of one
layer stack, trusses of one filament family, beams).  The Newton solver only sums what they
return; nothing in it knows which family it is talking to.

Protocol of an element set (duck-typed):

    name : str
    dofs : int array (n_elem, n_edof)
        global DOF indices of each element (see `endopipe.fem.state.DofMap`), in the element's
        own local order.
    evaluate(state, load) -> (fe, ke)
        fe (n_elem, n_edof): internal nodal forces (pN; moments in pN um) at `state`;
        ke (n_elem, n_edof, n_edof): consistent tangent d fe / d (DOF increment), with
        rotational increments spatial and multiplicative (see `endopipe.fem.state`).
        `load` is a dict of load-step scalars; "prestrain_scale" (0..1) multiplies every
        prestrain eps0 (ramped in the prestress step).
    energy(state, load) -> float
        stored energy (pN um); the residual is its gradient where the family is conservative.
    admissible(state) -> bool
        False when the state is unphysical for this family (an inverted tetrahedron, J <= 0);
        the solver then cuts the load step back.
    outputs(state, load) -> dict[str, np.ndarray]
        per-element results for post-processing (forces, strains), named with units.

Internal forces are "residual" contributions: at equilibrium sum(fe) = external forces.
"""

import numpy as _np


def per_element(value, n: int, name: str, positive: bool = False):
    """A scalar or (n,) parameter as a finite (n,) float array; `positive` also demands > 0."""
    arr = _np.asarray(value, float)
    if arr.ndim == 0:
        arr = _np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a scalar or an array of shape ({n},) (one per element), got shape {arr.shape}")
    if _np.any(~_np.isfinite(arr)):
        raise ValueError(f"{name} has non-finite entries; give finite numbers for every element")
    if positive and _np.any(arr <= 0.0):
        raise ValueError(f"{name} must be positive and finite for every element")
    return arr
