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
        `load` is a dict of the load-step parameters (name -> value at the current load
        fraction); a set reads the ones it declares in `load_parameters` and ignores the rest.
    energy(state, load) -> float
        stored energy (pN um); the residual is its gradient where the family is conservative.
    admissible(state) -> bool
        False when the state is unphysical for this family (an inverted tetrahedron, J <= 0);
        the solver then cuts the load step back.
    outputs(state, load) -> dict[str, np.ndarray]
        per-element results for post-processing (forces, strains), named with units.

Optional members (the solver uses them where present):

    load_parameters : dict[str, LoadParameter]
        the load-step parameters the set reads from `load` (trusses: "prestrain_scale"); a load
        step may set these by name (`LoadStep.parameters`), and a name no set declares is an error.
    start_increment(state)
        called at the start of every load increment with the last converged state.
    in_force_reference : bool (default True)
        False for numerical forces (a stabilisation), left out of the internal force scale
        |f_int|_abs of the solver's convergence test.

Internal forces are "residual" contributions: at equilibrium sum(fe) = external forces.
"""
from dataclasses import dataclass as _dataclass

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


@_dataclass(frozen=True)
class LoadParameter:
    """A load-step parameter an element set reads from `load`.

    `initial`: its value before the first step of a history; `step_default`: the value a step
    ramps it to when the step does not name it.
    """

    initial: float
    step_default: float


def declared_load_parameters(element_sets) -> dict:
    """name -> `LoadParameter` over the `load_parameters` of `element_sets` (in their order);
    sets that declare the same name must declare it alike."""
    declared = {}
    for es in element_sets:
        for name, parameter in getattr(es, "load_parameters", {}).items():
            if declared.setdefault(name, parameter) != parameter:
                raise ValueError(f"element set {es.name!r} declares the load parameter {name!r} as {parameter}, "
                                 f"another set as {declared[name]}")
    return declared
