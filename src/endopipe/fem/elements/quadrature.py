"""Shape functions and quadrature rules of the reference simplices.

Reference tetrahedron: vertices (0,0,0), (1,0,0), (0,1,0), (0,0,1), volume 1/6, barycentric
coordinates L0 = 1 - xi - eta - zeta, L1 = xi, L2 = eta, L3 = zeta.
Reference triangle: vertices (0,0), (1,0), (0,1), area 1/2, L0 = 1 - xi - eta, L1 = xi, L2 = eta.

Node orders are VTK's (the edge tables of `endopipe.reference_elements`):

- tet4: the four vertices; tet10: vertices, then mid-edge nodes
  4:(0,1) 5:(1,2) 6:(0,2) 7:(0,3) 8:(1,3) 9:(2,3);
- tri3: the three vertices; tri6: vertices, then 3:(0,1) 4:(1,2) 5:(2,0).

Quadratic shape functions: vertex a, N_a = L_a (2 L_a - 1); mid-edge node of edge (a, b),
N = 4 L_a L_b.

Quadrature rules (weights sum to the reference measure, all weights positive):

- tet degree 1: the centroid; degree 2: the symmetric 4-point rule with barycentric
  coordinates (a, b, b, b) and permutations, a = (5 + 3 sqrt 5) / 20, b = (5 - sqrt 5) / 20;
- tri degree 1: the centroid; degree 2: the 3 points (2/3, 1/6, 1/6) and permutations;
- any higher degree p: the collapsed (conical) Gauss-Jacobi product rule with
  n = ceil((p + 1) / 2) points per direction (n^3 points on the tetrahedron, n^2 on the
  triangle), exact for polynomials of total degree <= 2 n - 1.
"""
from __future__ import annotations

import numpy as np
from scipy.special import roots_jacobi

from endopipe.reference_elements import TET_EDGES, TRI_EDGES

#: (dimension, nodes per element) -> element kind
KINDS = {(3, 4): "tet4", (3, 10): "tet10", (2, 3): "tri3", (2, 6): "tri6"}


def _gauss_jacobi_01(n: int, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes/weights on [0, 1] for the weight (1 - u)^alpha: sum w f(u) = int_0^1 f (1-u)^alpha du."""
    x, w = roots_jacobi(n, alpha, 0.0)
    return (x + 1.0) / 2.0, w / 2.0 ** (alpha + 1.0)


def _conical_tet(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Collapsed product rule: xi = u, eta = v (1 - u), zeta = w (1 - u)(1 - v)."""
    u, wu = _gauss_jacobi_01(n, 2.0)
    v, wv = _gauss_jacobi_01(n, 1.0)
    s, ws = _gauss_jacobi_01(n, 0.0)
    U, V, S = np.meshgrid(u, v, s, indexing="ij")
    W = wu[:, None, None] * wv[None, :, None] * ws[None, None, :]
    pts = np.stack([U, V * (1 - U), S * (1 - U) * (1 - V)], axis=-1).reshape(-1, 3)
    return pts, W.reshape(-1)


def _conical_tri(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Collapsed product rule: xi = u, eta = v (1 - u)."""
    u, wu = _gauss_jacobi_01(n, 1.0)
    v, wv = _gauss_jacobi_01(n, 0.0)
    U, V = np.meshgrid(u, v, indexing="ij")
    pts = np.stack([U, V * (1 - U)], axis=-1).reshape(-1, 2)
    return pts, (wu[:, None] * wv[None, :]).reshape(-1)


def _check_degree(degree) -> int:
    if int(degree) != degree or degree < 1:
        raise ValueError(f"quadrature_degree must be a positive integer, got {degree!r}")
    return int(degree)


def tet_rule(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Points (nq, 3) and weights (nq,) on the reference tetrahedron, exact to `degree`."""
    degree = _check_degree(degree)
    if degree == 1:
        return np.full((1, 3), 0.25), np.array([1.0 / 6.0])
    if degree == 2:
        a = (5.0 + 3.0 * np.sqrt(5.0)) / 20.0
        b = (5.0 - np.sqrt(5.0)) / 20.0
        bary = np.full((4, 4), b) + np.eye(4) * (a - b)
        return bary[:, 1:].copy(), np.full(4, 1.0 / 24.0)
    return _conical_tet(int(np.ceil((degree + 1) / 2)))


def tri_rule(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Points (nq, 2) and weights (nq,) on the reference triangle, exact to `degree`."""
    degree = _check_degree(degree)
    if degree == 1:
        return np.full((1, 2), 1.0 / 3.0), np.array([0.5])
    if degree == 2:
        bary = np.full((3, 3), 1.0 / 6.0) + np.eye(3) * 0.5
        return bary[:, 1:].copy(), np.full(3, 1.0 / 6.0)
    return _conical_tri(int(np.ceil((degree + 1) / 2)))


def _barycentric(points: np.ndarray) -> np.ndarray:
    """(nq, d + 1) barycentric coordinates and their constant gradients (d + 1, d)."""
    points = np.atleast_2d(np.asarray(points, float))
    L = np.concatenate([1.0 - points.sum(axis=1, keepdims=True), points], axis=1)
    d = points.shape[1]
    dL = np.concatenate([-np.ones((1, d)), np.eye(d)], axis=0)
    return L, dL


def _linear(points):
    L, dL = _barycentric(points)
    return L, np.broadcast_to(dL, (L.shape[0],) + dL.shape).copy()


def _quadratic(points, edges):
    """N (nq, nen) and dN/dxi (nq, nen, d) of the quadratic simplex with the given edges."""
    L, dL = _barycentric(points)
    N_v = L * (2.0 * L - 1.0)
    dN_v = (4.0 * L - 1.0)[:, :, None] * dL[None, :, :]
    a, b = edges[:, 0], edges[:, 1]
    N_e = 4.0 * L[:, a] * L[:, b]
    dN_e = 4.0 * (L[:, a, None] * dL[None, b, :] + L[:, b, None] * dL[None, a, :])
    return np.concatenate([N_v, N_e], axis=1), np.concatenate([dN_v, dN_e], axis=1)


def shape_functions(kind: str, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shape functions N (nq, nen) and reference gradients dN/dxi (nq, nen, dim) at `points`."""
    points = np.atleast_2d(np.asarray(points, float))
    if kind in ("tet4", "tri3"):
        return _linear(points)
    if kind == "tet10":
        return _quadratic(points, TET_EDGES)
    if kind == "tri6":
        return _quadratic(points, TRI_EDGES)
    raise ValueError(f"unknown element kind {kind!r}; use one of tet4, tet10, tri3, tri6")


def reference_nodes(kind: str) -> np.ndarray:
    """Reference coordinates (nen, dim) of the element's nodes in VTK order."""
    if kind in ("tet4", "tet10"):
        v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
        edges = TET_EDGES
    elif kind in ("tri3", "tri6"):
        v = np.array([[0, 0], [1, 0], [0, 1]], float)
        edges = TRI_EDGES
    else:
        raise ValueError(f"unknown element kind {kind!r}; use one of tet4, tet10, tri3, tri6")
    if kind in ("tet4", "tri3"):
        return v
    return np.concatenate([v, 0.5 * (v[edges[:, 0]] + v[edges[:, 1]])], axis=0)


def element_kind(conn: np.ndarray, dim: int, what: str) -> str:
    """Kind of the elements in `conn` (n_elem, nen), checking its shape; `what` names the caller."""
    conn = np.asarray(conn)
    if conn.ndim != 2 or (dim, conn.shape[1]) not in KINDS:
        allowed = [n for (d, n) in KINDS if d == dim]
        raise ValueError(f"{what}: conn must have shape (n_elem, k) with k in {allowed}, got {conn.shape}")
    return KINDS[(dim, conn.shape[1])]
