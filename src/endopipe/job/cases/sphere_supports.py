"""Supports of the suspended sphere, shared by its compression and tension (paper Section 2.2).

Supports remove the rigid-body modes and nothing else: statically determinate sets that the
symmetric solution does not load.  The prestress set: the node nearest the centre (x, y, z), the
node nearest (R, 0, 0) (y, z) and the node nearest (0, R, 0) (z), consistent with the cell's
symmetry about z = 0, x = 0, y = 0 (the paper fixes the centre node only, which leaves the
rotation about z free).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from endopipe.fem.steps import Dirichlet, SolverOptions
from endopipe.job.cases.base import nearest_node, node_dofs


def sphere_supports(model, with_z: bool = True, pin_pole: bool = False):
    """Supports of the sphere.

    with_z (prestress): a determinate set, the centre node (x, y, z), the node nearest
    (R, 0, 0) (y, z) and the node nearest (0, R, 0) (z).  Between plates (with_z False) the
    plates hold z and no support may carry z (top and bottom forces then balance): the centre
    node (x, y) and the (R, 0, 0) node (y), the three in-plane rigid modes (determinate: no
    reaction at equilibrium); `pin_pole` adds the top pole node (x, y), which holds the tilts
    (the pins then carry the couple that keeps the prestressed cell from rolling over).  The pole is
    free through the prestress, so it is pinned where the step finds it (not pulled back to its
    undeformed x, y).  Without it the tilts are left to the plates and to
    `with_tilt_stabilization`.
    """
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    radius = np.abs(x0).max()
    c, a, b = nearest_node(x0, [0, 0, 0]), nearest_node(x0, [radius, 0, 0]), nearest_node(x0, [0, radius, 0])
    if not with_z:
        pins = [Dirichlet(node_dofs(top_pole_node(model), (0, 1)), 0.0, from_step_start=True)] if pin_pole else []
        return [Dirichlet(node_dofs(c, (0, 1))), Dirichlet(node_dofs(a, (1,))), *pins]
    return [Dirichlet(node_dofs(c, (0, 1, 2))), Dirichlet(node_dofs(a, (1, 2))), Dirichlet(node_dofs(b, (2,)))]


def bonded_plate_supports(model, pin_pole: bool = False):
    """(Dirichlet supports, provisional supports) of the sphere between bonded plates.

    Each plate ties the node it touches where the step starts in all three directions, so the
    translations and the tilts are held by the plates and the centre node needs no support.
    The one rigid mode left, the spin about the line through the two tied poles, is held by
    the (R, 0, 0) node's y until the plates have tied a third node off that line; the support
    is then released (`endopipe.fem.contact.ProvisionalSupport`): a determinate set whose
    reaction is the moment of the pseudo-viscous forces about the axis, at equilibrium zero
    without them.  `pin_pole` (the reading `pole_support: pinned`) adds the top pole pin in x and
    y, which falls on the top plate's bonded pole node and so coincides with the bond."""
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    a = nearest_node(x0, [np.abs(x0).max(), 0, 0])
    pins = [Dirichlet(node_dofs(top_pole_node(model), (0, 1)), 0.0, from_step_start=True)] if pin_pole else []
    return pins, [(node_dofs(a, (1,)), ("top", "bottom"))]


def top_pole_node(model) -> int:
    """The sphere's mesh node nearest (0, 0, R)."""
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    return nearest_node(x0, [0, 0, np.abs(x0).max()])


def with_tilt_stabilization(model, cfg, options: SolverOptions) -> SolverOptions:
    """Options whose pseudo-viscous stabilisation also acts on the top pole node (x, y).

    Between frictionless plates that touch only the poles the sphere's tilts about x and y
    have no stiffness; a force c (u - u_increment_start) at the pole (c =
    solver.sphere_tilt_stabilization_pN_per_um) removes them from the tangent without holding
    the cell: it vanishes as increments shrink and is summarised with the MT network's.
    """
    c = float(cfg["solver"]["sphere_tilt_stabilization_pN_per_um"])
    if c <= 0.0:
        return options
    pole_dofs = np.array(node_dofs(top_pole_node(model), (0, 1)), dtype=np.int64)
    if options.stabilization is None:
        return replace(options, stabilization=(pole_dofs, c))
    dofs = np.asarray(options.stabilization[0], dtype=np.int64).reshape(-1)
    c_dofs = np.broadcast_to(np.asarray(options.stabilization[1], dtype=float), dofs.shape)
    return replace(options, stabilization=(np.concatenate([dofs, pole_dofs]), np.concatenate([c_dofs, [c, c]])))
