"""The tetrahedron and triangle geometry of the pictures: outer surfaces of a set of
tetrahedra, their quadratic elements split into linear pieces, plane sections, and the
vertical exaggeration of thin slabs.

Node numbering, edges and faces are those of `endopipe.reference_elements` (VTK's order).
"""
from __future__ import annotations

import numpy as np

from endopipe.reference_elements import TET_EDGES, TET_FACES, TRI_EDGES

SLAB_EXAGGERATION = 10.0
#: Face k of the tetrahedron (`TET_FACES`) is opposite corner k.
FACE_OPPOSITE_CORNER = np.arange(4)
#: tetra10 node on the edge between corners a and b: TET10_MID_NODE[a, b] (-1 on the diagonal).
TET10_MID_NODE = np.full((4, 4), -1)
for _k, (_a, _b) in enumerate(TET_EDGES):
    TET10_MID_NODE[_a, _b] = TET10_MID_NODE[_b, _a] = 4 + _k
#: tetra10 as eight linear tetrahedra: four corner tets and the inner octahedron split along 6-8.
TET10_SUBTETS = np.array([[0, 4, 6, 7], [4, 1, 5, 8], [6, 5, 2, 9], [7, 8, 9, 3],
                          [6, 8, 4, 5], [6, 8, 5, 9], [6, 8, 9, 7], [6, 8, 7, 4]])
#: triangle6 (nodes 3, 4, 5 on the edges of `TRI_EDGES`) as four linear triangles.
TRI6_SUBTRIS = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])
#: The tetrahedron's edges in the order a section visits them: 01, 02, 03, 12, 13, 23.  The
#: corners of each cut polygon come in this order, which the section pictures were drawn with.
SECTION_EDGES = TET_EDGES[[0, 2, 3, 1, 4, 5]]


def boundary_faces(tets, points=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Faces used by exactly one of the tetrahedra `tets` (m, 4 or 10): the outer surface of the set.

    Returns (faces (f, 3) corner node ids, owner (f,) row of `tets`, local (f, 3) local corner
    indices in the owner).  With `points` (n, 3) every face is ordered so that its normal
    (right-hand rule) points out of its tetrahedron; without, the order assumes positively
    oriented tetrahedra.  Faces come sorted by (owner, face number): deterministic.
    """
    tets = np.asarray(tets, np.int64)
    if tets.ndim != 2 or tets.shape[1] not in (4, 10):
        raise ValueError(f"boundary_faces: expected (m, 4) or (m, 10) tetrahedra, got shape {tets.shape}")
    m = len(tets)
    if m == 0:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64), np.zeros((0, 3), np.int64)
    local = np.broadcast_to(TET_FACES, (m, 4, 3)).reshape(-1, 3).copy()
    owner = np.repeat(np.arange(m), 4)
    faces = np.take_along_axis(tets[owner], local, axis=1)
    _u, inverse, counts = np.unique(np.sort(faces, axis=1), axis=0, return_inverse=True, return_counts=True)
    once = counts[inverse.ravel()] == 1
    faces, owner, local = faces[once], owner[once], local[once]
    opposite = np.tile(FACE_OPPOSITE_CORNER, m)[once]
    if points is not None:
        x = np.asarray(points, float)
        a, b, c = x[faces[:, 0]], x[faces[:, 1]], x[faces[:, 2]]
        normal = np.cross(b - a, c - a)
        inward = np.einsum("ij,ij->i", normal, x[tets[owner, opposite]] - a) > 0
        local[inward] = local[inward][:, [0, 2, 1]]
        faces[inward] = faces[inward][:, [0, 2, 1]]
    return faces, owner, local


def surface_triangles(tets, points=None) -> tuple[np.ndarray, np.ndarray]:
    """Drawable triangles of the outer surface of `tets`: (tris (t, 3) node ids, owner (t,) tet row).

    Linear tetrahedra: one triangle per boundary face; tetra10: four sub-triangles through the
    mid-side nodes (so the curved faces of the deformed shape show).  Outward when `points` given.
    """
    tets = np.asarray(tets, np.int64)
    faces, owner, local = boundary_faces(tets, points)
    if tets.shape[1] == 4 or len(faces) == 0:
        return faces, owner
    a, b, c = local[:, 0], local[:, 1], local[:, 2]
    lab, lbc, lca = TET10_MID_NODE[a, b], TET10_MID_NODE[b, c], TET10_MID_NODE[c, a]
    loc = np.stack([np.stack(s, axis=1) for s in ((a, lab, lca), (lab, b, lbc), (lca, lbc, c), (lab, lbc, lca))],
                   axis=1)  # (f, 4, 3)
    tris = np.take_along_axis(tets[owner][:, None, :].repeat(4, axis=1), loc, axis=2)
    return tris.reshape(-1, 3), np.repeat(owner, 4)


def membrane_triangles(conn) -> np.ndarray:
    """Linear triangles (t, 3) of membrane cells (triangle or triangle6)."""
    conn = np.asarray(conn, np.int64)
    if conn.shape[1] == 6:
        return conn[:, TRI6_SUBTRIS].reshape(-1, 3)
    return conn[:, :3]


def linear_subtets(tets) -> tuple[np.ndarray, np.ndarray]:
    """Linear tetrahedra (s, 4) covering `tets` and the row of the element each comes from."""
    tets = np.asarray(tets, np.int64)
    if tets.shape[1] == 4:
        return tets, np.arange(len(tets))
    return tets[:, TET10_SUBTETS].reshape(-1, 4), np.repeat(np.arange(len(tets)), len(TET10_SUBTETS))


def section_polygons(tets, x_ref, x_draw, axis: int, position: float):
    """Cut linear tetrahedra `tets` (s, 4) by the plane x_ref[:, axis] = position.

    Returns (triangles (p, 3, 3) in `x_draw` coordinates, source (p,) row of `tets`): each cut
    tetrahedron gives a triangle or a quadrilateral (two triangles).  The cut is made in the
    reference configuration (a material section) and its points follow the edges into `x_draw`.
    """
    tets = np.asarray(tets, np.int64)
    d = x_ref[tets, axis] - position  # (s, 4)
    ia, ib = SECTION_EDGES[:, 0], SECTION_EDGES[:, 1]
    da, db = d[:, ia], d[:, ib]  # (s, 6)
    cut = (da * db) < 0
    n_cut = cut.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(cut, da / (da - db), 0.0)
    na, nb = tets[:, ia], tets[:, ib]
    p_ref = x_ref[na] + t[..., None] * (x_ref[nb] - x_ref[na])  # (s, 6, 3)
    p_draw = x_draw[na] + t[..., None] * (x_draw[nb] - x_draw[na])
    plane_axes = [k for k in range(3) if k != axis]
    out, src = [], []
    for n in (3, 4):
        rows = np.flatnonzero(n_cut == n)
        if not len(rows):
            continue
        order = np.argsort(~cut[rows], axis=1, kind="stable")[:, :n]  # the cut edges first
        pr = np.take_along_axis(p_ref[rows], order[..., None], axis=1)
        pd = np.take_along_axis(p_draw[rows], order[..., None], axis=1)
        if n == 4:  # order the quadrilateral's corners around its centre (in the plane)
            q = pr[..., plane_axes] - pr[..., plane_axes].mean(axis=1, keepdims=True)
            ang = np.argsort(np.arctan2(q[..., 1], q[..., 0]), axis=1, kind="stable")
            pd = np.take_along_axis(pd, ang[..., None], axis=1)
            out += [pd[:, [0, 1, 2]], pd[:, [0, 2, 3]]]
            src += [rows, rows]
        else:
            out.append(pd)
            src.append(rows)
    if not out:
        return np.zeros((0, 3, 3)), np.zeros(0, np.int64)
    return np.concatenate(out), np.concatenate(src)


def section_segments(tris, x_ref, x_draw, axis: int, position: float) -> np.ndarray:
    """Segments (k, 2, 3), in `x_draw` coordinates, where triangles `tris` (t, 3) cross x_ref[:, axis] = position."""
    tris = np.asarray(tris, np.int64)
    if not len(tris):
        return np.zeros((0, 2, 3))
    d = x_ref[tris, axis] - position
    da, db = d[:, TRI_EDGES[:, 0]], d[:, TRI_EDGES[:, 1]]
    cut = da * db < 0
    rows = np.flatnonzero(cut.sum(axis=1) == 2)
    if not len(rows):
        return np.zeros((0, 2, 3))
    order = np.argsort(~cut[rows], axis=1, kind="stable")[:, :2]
    e = TRI_EDGES[order]  # (k, 2, 2)
    na = np.take_along_axis(tris[rows], e[..., 0], axis=1)
    nb = np.take_along_axis(tris[rows], e[..., 1], axis=1)
    dA, dB = x_ref[na, axis] - position, x_ref[nb, axis] - position
    t = dA / (dA - dB)
    return x_draw[na] + t[..., None] * (x_draw[nb] - x_draw[na])


def z_exaggeration(points) -> float:
    """Vertical exaggeration for drawing: SLAB_EXAGGERATION for thin slabs (height < 0.2 x width), else 1."""
    x = np.asarray(points, float)
    ext = x.max(axis=0) - x.min(axis=0)
    return SLAB_EXAGGERATION if ext[2] < 0.2 * max(ext[0], ext[1]) else 1.0


def exaggeration_note(exag: float) -> str:
    """The title's note of a vertical exaggeration ('' for none)."""
    return f"z exaggerated ×{exag:g}" if exag != 1.0 else ""
