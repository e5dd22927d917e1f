"""Integrals over the reference faces of the slab models (flat, dome): node weights, the top
face's area and the nodal forces of a uniform traction.  Shared by the shear and biaxial cases
and the shear's quantities."""
from __future__ import annotations

import numpy as np


def face_node_weights_um2(model, face: str = "top") -> np.ndarray:
    """Integral of every node's surface shape function over the reference face `face` (um^2)."""
    from endopipe.fem.elements.quadrature import shape_functions, tri_rule

    tris = model.face_tris(face)
    x0 = model.state0.x0_um
    kind = "tri6" if tris.shape[1] == 6 else "tri3"
    pts, wts = tri_rule(2)
    n_q, dn_q = shape_functions(kind, pts)  # (q, nen), (q, nen, 2)
    xe = x0[tris]  # (e, nen, 3)
    g = np.einsum("qal,eai->eqil", dn_q, xe)
    da = np.linalg.norm(np.cross(g[..., 0], g[..., 1]), axis=-1) * wts  # (e, q)
    weights = np.einsum("qa,eq->ea", n_q, da)
    return np.bincount(tris.ravel(), weights=weights.ravel(), minlength=x0.shape[0])


def top_face_area_um2(model) -> float:
    return float(face_node_weights_um2(model).sum())


def top_face_traction_forces(model, total_force_pN: float, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Nodal forces of a uniform traction on the top face adding up to `total_force_pN` along `axis`.

    Consistent lumping: node weights are the integrals of the surface shape functions over the
    reference top face (for 6-node triangles the corners get 0 and the mid-edge nodes 1/3).
    """
    w = face_node_weights_um2(model)
    nodes = np.unique(model.face_tris("top"))
    return 3 * nodes + axis, total_force_pN * w[nodes] / w.sum()
