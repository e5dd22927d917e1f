"""The prestress step of every load case, and when the MTs and IFs join it.

Paper, Section 2: "the experimentally measured prestrain of 24% was always assigned to AFs in
the first load step to generate their prestress (initial force without load) essential for the
cell shape stability."  The AF/AB prestrain is ramped in (the trusses' load parameter
"prestrain_scale" goes 0 -> 1 in a first step) while only the supports act.
`topology.prestress_order` reads the sentence two ways:

- together (default): every element set is present through the step, as in one ANSYS model
  whose elements all exist from the first load step (the paper names no element birth); the
  MTs and IFs take part in balancing the prestress.
- actin_first: the prestress is an "initial force without load" of the AF network alone; the
  MTs and IFs are attached after it, stress-free in the prestressed state.  During the step
  their own nodes (centrosome, MT inner nodes) and every rotation are held; then those nodes
  are carried along with the cell (the displacement of the tetrahedron that contains each one,
  interpolated linearly from its corners), and the MT and IF element sets are rebuilt with the
  prestressed positions as their reference (IFs keep their waviness eps0 = +0.2 from there).
"""
from __future__ import annotations

import numpy as np

from endopipe.job.model import filament_element_set
from endopipe.job.checkpoint import checkpointed_solve as solve
from endopipe.fem.steps import Dirichlet, LoadStep, SolveResult, SolverOptions

PRESTRESS_ORDERS = ("together", "actin_first")
LATE_FAMILIES = ("MT", "IF")  # attached after the prestress with `actin_first`


def prestress_step(cfg_case: dict, supports: list) -> LoadStep:
    """The step that ramps the prestrain in, `cases.<model>.<case>.prestress_increments` increments.

    It names no load parameter: the trusses' prestrain_scale ramps from 0 to its step default 1,
    and sets without trusses (no_CSK; no_AF's early sets with `actin_first`) have none to set.
    """
    return LoadStep("prestress", dirichlet=supports, n_increments=int(cfg_case["prestress_increments"]))


def run_prestress(model, cfg: dict, cfg_case: dict, supports: list, options: SolverOptions,
                  on_increment=None) -> SolveResult:
    """Solve the prestress step of `model` with the reading `topology.prestress_order` of `cfg`.

    With `actin_first`, `model.element_sets` and `model.families` hold the rebuilt MT and IF
    sets on return, so every later step and every output uses them.
    """
    order = cfg["topology"]["prestress_order"]
    if order not in PRESTRESS_ORDERS:
        raise ValueError(f"topology.prestress_order: {order!r} -- must be one of {', '.join(PRESTRESS_ORDERS)}")
    late = [fam for fam in LATE_FAMILIES if fam in model.families]
    if order == "together" or not late:
        return solve(model.element_sets, model.dofmap, model.state0, [prestress_step(cfg_case, supports)],
                     options, on_increment, periodic=getattr(model, "constraints", None))
    dm = model.dofmap
    held = np.concatenate([model.floating_translation_dofs(), np.arange(3 * dm.n_nodes, dm.n_dofs)])
    early_sets = [es for es in model.element_sets if es.name not in late]
    step = prestress_step(cfg_case, [*supports, Dirichlet(held)] if held.size else supports)
    pre = solve(early_sets, dm, model.state0, [step], options, on_increment, periodic=getattr(model, "constraints", None))

    state = pre.state.copy()
    floating = np.arange(model.n_mesh_nodes, dm.n_nodes)
    if floating.size:
        state.u_um[floating] = displacement_in_tetrahedra(model.mesh, pre.state.u_um, model.state0.x0_um[floating])
    x_ref = state.x_um
    for fam in late:
        old = model.families[fam]
        section = model.sections[fam]
        new = filament_element_set(fam, old.conn, x_ref, dm, section, cfg)
        model.element_sets[model.element_sets.index(old)] = new
        model.families[fam] = new
    pre.state = state
    pre.element_sets = list(model.element_sets)
    return pre


def displacement_in_tetrahedra(mesh: dict, u_um: np.ndarray, points_um: np.ndarray) -> np.ndarray:
    """Displacement (n, 3) at `points_um` (n, 3) (reference positions): linear interpolation from
    the corner nodes of the tetrahedron containing each point, u = sum_i lambda_i u_i with the
    barycentric coordinates lambda; a point in no tetrahedron takes the one it is closest to
    being inside (largest smallest lambda)."""
    x = np.asarray(mesh["points_um"], float)
    corners = np.asarray(mesh["tets"], dtype=np.int64)[:, :4]
    x0 = x[corners[:, 0]]
    edges = np.stack([x[corners[:, k]] - x0 for k in (1, 2, 3)], axis=2)  # (n_tet, 3, 3), columns
    inv = np.linalg.inv(edges)
    out = np.empty((len(points_um), 3))
    for k, p in enumerate(np.asarray(points_um, float)):
        lam123 = np.einsum("tij,tj->ti", inv, p - x0)
        lam = np.column_stack([1.0 - lam123.sum(axis=1), lam123])
        best = int(np.argmax(lam.min(axis=1)))
        out[k] = lam[best] @ u_um[corners[best]]
    return out
