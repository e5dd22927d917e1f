"""Element geometry checks of tetrahedral meshes: quality, Jacobians, volumes, edge lengths.

Lengths in um, volumes in um^3.  Node order is VTK's, edges and faces those of
`endopipe.reference_elements`: tet10 mid nodes 4:(0,1) 5:(1,2) 6:(0,2) 7:(0,3) 8:(1,3) 9:(2,3).

Quality is gamma = 3 r_in / R_circ of the straight-sided tetrahedron (its four vertices),
the inscribed over the circumscribed sphere radius scaled to 1 for the regular tetrahedron;
it is the measure gmsh calls "gamma".
"""
from __future__ import annotations

import numpy as np

from endopipe.reference_elements import TET_DL_DXI, TET_EDGES, TET_FACES


def tet_quadrature(n: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Collapsed (Duffy) Gauss rule on the unit tetrahedron: points (n^3, 3), weights summing to 1/6.

    xi = u, eta = (1 - u) v, zeta = (1 - u)(1 - v) w with Jacobian (1 - u)^2 (1 - v); with n
    Gauss-Legendre points per direction it integrates polynomials of degree 2n - 3 exactly
    (n = 3: degree 3, enough for det J of the quadratic tetrahedron).
    """
    g, w = np.polynomial.legendre.leggauss(n)
    g, w = 0.5 * (g + 1.0), 0.5 * w
    u, v, s = np.meshgrid(g, g, g, indexing="ij")
    wu, wv, ws = np.meshgrid(w, w, w, indexing="ij")
    xi = np.column_stack([u.ravel(), ((1 - u) * v).ravel(), ((1 - u) * (1 - v) * s).ravel()])
    weight = (wu * wv * ws * (1 - u) ** 2 * (1 - v)).ravel()
    return xi, weight


def tet_shape_gradients(xi: np.ndarray, n_nodes: int) -> np.ndarray:
    """dN_a/dxi_j (n_q, n_nodes, 3) of the 4- or 10-node tetrahedron (VTK order) at points xi (n_q, 3).

    Barycentrics L = (1 - xi - eta - zeta, xi, eta, zeta); corners N_i = L_i (2 L_i - 1),
    mid node of edge (i, j): N = 4 L_i L_j.
    """
    xi = np.atleast_2d(np.asarray(xi, float))
    lam = np.column_stack([1.0 - xi.sum(axis=1), xi])
    if n_nodes == 4:
        dndl = np.broadcast_to(np.eye(4), (len(xi), 4, 4))
    elif n_nodes == 10:
        dndl = np.zeros((len(xi), 10, 4))
        for i in range(4):
            dndl[:, i, i] = 4.0 * lam[:, i] - 1.0
        for k, (i, j) in enumerate(TET_EDGES):
            dndl[:, 4 + k, i] = 4.0 * lam[:, j]
            dndl[:, 4 + k, j] = 4.0 * lam[:, i]
    else:
        raise ValueError(f"tetrahedra have 4 or 10 nodes, not {n_nodes}")
    return dndl @ TET_DL_DXI


def jacobian_determinants(points_um: np.ndarray, tets: np.ndarray, n_quad: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """det J (n_tet, n_q) of the isoparametric map at the collapsed Gauss points, and the weights."""
    xi, w = tet_quadrature(n_quad)
    dn = tet_shape_gradients(xi, tets.shape[1])
    x = points_um[tets]  # (c, a, i)
    jac = np.einsum("cai,qaj->cqij", x, dn)
    return np.linalg.det(jac), w


def tet_volumes_um3(points_um: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Volume of each (possibly curved) tetrahedron, int det J dxi, exact for order <= 2."""
    det, w = jacobian_determinants(points_um, tets)
    return det @ w


def straight_volumes_um3(points_um: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Signed volume of the straight-sided tetrahedra of the four vertices, det[b-a, c-a, d-a] / 6."""
    p = points_um[tets[:, :4]]
    return np.einsum("ci,ci->c", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0])) / 6.0


def tet_gamma(points_um: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """gamma = 3 r_in / R_circ of the straight-sided tetrahedra (1 regular, 0 degenerate).

    r_in = 3 V / (sum of face areas); with a, b, c the edges from vertex 0,
    R_circ = |a^2 (b x c) + b^2 (c x a) + c^2 (a x b)| / (12 |V|).
    """
    p = points_um[tets[:, :4]]
    a, b, c = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]
    vol = np.abs(np.einsum("ci,ci->c", a, np.cross(b, c))) / 6.0
    area = np.zeros(len(p))
    for f in TET_FACES:
        area += 0.5 * np.linalg.norm(np.cross(p[:, f[1]] - p[:, f[0]], p[:, f[2]] - p[:, f[0]]), axis=1)
    num = (np.sum(a * a, 1)[:, None] * np.cross(b, c) + np.sum(b * b, 1)[:, None] * np.cross(c, a)
           + np.sum(c * c, 1)[:, None] * np.cross(a, b))
    r_circ = np.linalg.norm(num, axis=1) / np.maximum(12.0 * vol, 1e-300)
    r_in = 3.0 * vol / np.maximum(area, 1e-300)
    return np.where(vol > 0, 3.0 * r_in / np.maximum(r_circ, 1e-300), 0.0)


def edge_lengths_um(points_um: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Lengths of the unique straight edges (vertex to vertex) of the tetrahedra."""
    e = np.sort(tets[:, TET_EDGES].reshape(-1, 2), axis=1)
    e = np.unique(e, axis=0)
    return np.linalg.norm(points_um[e[:, 1]] - points_um[e[:, 0]], axis=1)


def quality_summary(gamma: np.ndarray) -> dict:
    """Worst, 5th percentile and median of a quality array."""
    return {
        "gamma_min": float(gamma.min()),
        "gamma_p05": float(np.percentile(gamma, 5)),
        "gamma_median": float(np.median(gamma)),
    }


def tets_crossed_by_vertical(points_um: np.ndarray, tets: np.ndarray, x_um: float, y_um: float,
                             z_lo_um: float, z_hi_um: float, n_samples: int = 400) -> int:
    """How many straight-sided tetrahedra the vertical segment (x, y, z_lo..z_hi) passes through.

    Sampled at `n_samples` heights (midpoints of equal sub-intervals); each sample is located
    by its barycentric coordinates in the tetrahedra whose plan bounding box holds (x, y).
    """
    p = points_um[tets[:, :4]]
    near = (p[:, :, 0].min(1) <= x_um) & (p[:, :, 0].max(1) >= x_um) & (p[:, :, 1].min(1) <= y_um) & (p[:, :, 1].max(1) >= y_um)
    idx = np.flatnonzero(near)
    if idx.size == 0:
        return 0
    q = p[idx]
    t = np.stack([q[:, 1] - q[:, 0], q[:, 2] - q[:, 0], q[:, 3] - q[:, 0]], axis=2)  # (c, i, j)
    tinv = np.linalg.inv(t)
    z = z_lo_um + (np.arange(n_samples) + 0.5) / n_samples * (z_hi_um - z_lo_um)
    s = np.column_stack([np.full(n_samples, x_um), np.full(n_samples, y_um), z])  # (s, 3)
    lam = np.einsum("cij,csj->csi", tinv, s[None, :, :] - q[:, None, 0, :])
    lam0 = 1.0 - lam.sum(axis=2)
    inside = (lam.min(axis=2) >= -1e-12) & (lam0 >= -1e-12)
    return int(np.count_nonzero(inside.any(axis=1)))
