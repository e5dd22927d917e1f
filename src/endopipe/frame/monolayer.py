"""A monolayer of the paper's flat (or dome) cells on the hexagonal lattice, joined at their
lateral faces (the paper's outlook: "the model can be expanded to a cell population in the
endothelium layer").

Lengths in um.  One cell is meshed with periodic lateral faces (`frame.mesh.build_mesh`,
`periodic_sides`), so that the lattice translates of it meet node for node; the monolayer is
that mesh and its cytoskeleton tiled over the cell centres, then mapped by the elongation.

- Lattice: the hexagon has a corner on +x; its side k (between corners k and k + 1) has the
  outward normal d_k at 30 + 60 k deg and lies at the inradius r_i = sqrt(3)/2 x edge.  The
  neighbour across side k is centred at 2 r_i d_k.  `rings` rings round the centre cell give
  1 + 3 rings (rings + 1) cells (7, 19, ...), cell 0 the centre.
- Elongation e along the flow (x): the whole monolayer, nuclei and cytoskeleton included, is
  mapped by diag(sqrt(e), 1 / sqrt(e), 1).  The map keeps the area and the volume, so the
  elongated cell has the regular cell's size; e = 1 is the paper's regular hexagon.
- Junction readings: `tied` merges the coinciding nodes of two neighbours' lateral faces (perfect
  adhesion); `springs` keeps both and pairs them, the springs' stiffness coming from the
  config's materials (`job.model`).  In both, each cell keeps its own membrane on its lateral
  faces.  A junction (edge) is one shared face: cell a, cell b and the node pairs with their
  weights (a node's HRZ-lumped share of the face area, every share > 0), the face normal from a
  to b, and each node's position along the edge (0 and 1 at the three-cell vertices).
"""
from __future__ import annotations

import json

import numpy as np

from endopipe.frame.geometry import hexagon_corners_um

JUNCTION_READINGS = ("tied", "springs")
#: Face ids of the monolayer mesh: the single cell's three, and the lateral faces two cells share.
MONOLAYER_FACE_IDS = {"top": 1, "bottom": 2, "side": 3, "junction": 4}
_MATCH_TOL_UM = 1e-9


class MonolayerError(ValueError):
    """The cells do not tile (a lateral face without its matching neighbour face)."""


def side_normals() -> np.ndarray:
    """(6, 2) outward unit normals of the hexagon's sides, d_k at 30 + 60 k deg."""
    a = np.radians(30.0 + 60.0 * np.arange(6))
    return np.column_stack([np.cos(a), np.sin(a)])


def lattice_cells(rings: int) -> np.ndarray:
    """(n, 2) integer axial coordinates (i, j) of the cells within `rings` hexagonal steps of
    the centre, centre first, then ring by ring; centre of cell (i, j) = i L_0 + j L_1 with
    L_k = 2 r_i d_k."""
    if int(rings) != rings or rings < 1:
        raise ValueError(f"rings must be an integer >= 1, got {rings!r}")
    cells = np.array([(i, j) for i in range(-rings, rings + 1) for j in range(-rings, rings + 1)], dtype=np.int64)
    cells = cells[ring_of(cells) <= rings]
    return cells[np.lexsort((cells[:, 1], cells[:, 0], ring_of(cells)))]  # by ring, then (i, j)


def ring_of(axial: np.ndarray) -> np.ndarray:
    """The ring (hexagonal steps from the centre cell) of each cell of axial coordinates (n, 2):
    max(|i|, |j|, |i + j|)."""
    axial = np.asarray(axial, np.int64)
    return np.max(np.abs(np.column_stack([axial, axial.sum(axis=1)])), axis=1)


def cell_centres_um(rings: int, edge_um: float) -> np.ndarray:
    """(n, 2) plan centres of the regular (not yet elongated) cells."""
    d = side_normals()
    inradius = 0.5 * np.sqrt(3.0) * edge_um
    axial = lattice_cells(rings)
    return axial[:, :1] * (2.0 * inradius * d[0]) + axial[:, 1:] * (2.0 * inradius * d[1])


def elongation_matrix(elongation: float) -> np.ndarray:
    """diag(sqrt(e), 1 / sqrt(e), 1): the area- and volume-preserving stretch along x."""
    if not elongation > 0.0:
        raise ValueError(f"elongation must be > 0, got {elongation!r}")
    r = np.sqrt(float(elongation))
    return np.diag([r, 1.0 / r, 1.0])


def side_of_points(points_um: np.ndarray, edge_um: float, tol_um: float = 1e-6) -> np.ndarray:
    """(n, 6) bool: point lies on side k of the regular cell centred at the origin."""
    inradius = 0.5 * np.sqrt(3.0) * edge_um
    proj = np.asarray(points_um)[:, :2] @ side_normals().T
    return np.abs(proj - inradius) <= tol_um


def hrz_face_weights_um2(points_um: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Each node's share of the area of the straight-sided faces `tris` (tri3 or tri6), by HRZ
    lumping (Hinton, Rock and Zienkiewicz 1976): the diagonal of the consistent matrix
    int N_i N_j dA scaled so that an element's shares add up to its area A.  tri3: A/3 each;
    tri6: int N_i^2 dA is A/30 at a corner and 8A/45 at a mid-edge node, so the shares are A/19
    and 16A/57.  Every share is positive (for tri6 the row sums would give the corners 0).
    The junction faces are planar, so A is the corners' triangle."""
    tris = np.asarray(tris, np.int64)
    p = np.asarray(points_um, float)
    area = 0.5 * np.linalg.norm(np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]]), axis=1)
    if tris.shape[1] == 6:
        fractions = np.array([1 / 19, 1 / 19, 1 / 19, 16 / 57, 16 / 57, 16 / 57])
    else:
        fractions = np.full(3, 1 / 3)
    return np.bincount(tris.ravel(), weights=(area[:, None] * fractions).ravel(), minlength=len(p))


def _smallest_of_class(n: int, pairs: np.ndarray) -> np.ndarray:
    """Smallest member of each node's class under the identification `pairs` (m, 2): the
    connected components of the graph whose edges are the pairs."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    smallest = np.full(label.max() + 1, n, np.int64)
    np.minimum.at(smallest, label, np.arange(n))
    return smallest[label]


def _copies(ids: np.ndarray, n_copies: int, stride: int) -> np.ndarray:
    """(n_copies, *ids.shape): copy c of the index array `ids` offset by c x stride."""
    ids = np.asarray(ids, np.int64)
    return ids[None] + (np.arange(n_copies) * stride).reshape((-1,) + (1,) * ids.ndim)


def _translated(points_um: np.ndarray, centres_um: np.ndarray) -> np.ndarray:
    """(n_centres x n, 3): the points (n, 3) moved to every plan centre (n_centres, 2)."""
    offsets = np.column_stack([centres_um, np.zeros(len(centres_um))])
    return (np.asarray(points_um, float)[None] + offsets[:, None]).reshape(-1, 3)


def position_along_side(points_um: np.ndarray, k: int, edge_um: float) -> np.ndarray:
    """(n,) where the regular cell's points on side k lie along it: 0 at corner k, 1 at corner
    k + 1 (the three-cell vertices)."""
    corner = hexagon_corners_um(edge_um)
    c0, c1 = corner[k], corner[(k + 1) % 6]
    return np.clip((np.asarray(points_um)[:, :2] - c0) @ (c1 - c0) / edge_um**2, 0.0, 1.0)


def elongated_side_normals(sides, elongation: float) -> np.ndarray:
    """(n, 3) unit normals of the sides `sides` after the elongation map E (normals map by E^-T)."""
    plan = side_normals()[list(sides)] @ np.linalg.inv(elongation_matrix(elongation))[:2, :2]
    plan /= np.linalg.norm(plan, axis=1)[:, None]
    return np.column_stack([plan, np.zeros(len(plan))])


def opposite_side_nodes(points_um: np.ndarray, on_side: np.ndarray, k: int, edge_um: float) -> tuple:
    """(nodes on side k, the node on side k + 3 that each is moved to by the lattice translation
    L_k) of one periodic cell mesh; `MonolayerError` naming both sides if they do not match node
    for node within 1e-9 x the edge (a mesh that is not periodic)."""
    from scipy.spatial import cKDTree

    mine = np.flatnonzero(on_side[:, k])
    theirs = np.flatnonzero(on_side[:, (k + 3) % 6])
    translation = lattice_vectors_um(edge_um)[k % 3] * (1.0 if k < 3 else -1.0)  # L_{k+3} = -L_k
    dist, match = cKDTree(points_um[theirs]).query(points_um[mine] - translation)
    if len(mine) != len(theirs) or dist.max() > _MATCH_TOL_UM * max(1.0, edge_um):
        raise MonolayerError(
            f"side {k} / side {(k + 3) % 6}: side {k} of a cell and side {(k + 3) % 6} of its neighbour (or image) do not "
            f"match node for node ({len(mine)} against {len(theirs)} nodes, largest gap {dist.max():.3g} um): the cell "
            "mesh is not periodic; mesh it with periodic_sides")
    return mine, theirs[match]


def tile_monolayer(unit: dict, rings: int, edge_um: float, elongation: float, junction: str) -> dict:
    """The monolayer mesh (NPZ arrays, as `frame.mesh.MeshData.npz_arrays` plus the cell and
    junction arrays below) from one cell's periodic mesh `unit` (arrays of
    `MeshData.npz_arrays`); its `anchor_nodes` are those of the topology `tile_topology` gives.

    Added arrays: `tet_cell`, `surface_tri_cell`, `nucleus_tri_cell`, `cell_centres_um` (n_cells,
    2, after the elongation), `lattice_axial`; per junction node pair `junction_node_a`,
    `junction_node_b` (equal when tied), `junction_edge`, `junction_weight_um2`,
    `junction_normal` (from a to b), `junction_position` (along the edge, 0-1); per junction
    edge `junction_cells` (cell a, cell b), `junction_side` (side of cell a).
    """
    if junction not in JUNCTION_READINGS:
        raise ValueError(f"unknown junction reading {junction!r}; choose one of {', '.join(JUNCTION_READINGS)}")
    p_unit = np.asarray(unit["points_um"], float)
    n_unit = len(p_unit)
    axial = lattice_cells(rings)
    centres = cell_centres_um(rings, edge_um)
    n_cells = len(centres)

    # --- which lateral faces are shared, and their node pairs (before any merging) ----------
    tris_unit = np.asarray(unit["surface_tris"], np.int64)
    face_unit = np.asarray(unit["surface_tri_face"])
    side_rows = np.flatnonzero(face_unit == MONOLAYER_FACE_IDS["side"])
    on_side = side_of_points(p_unit, edge_um)
    tri_side = np.full(len(side_rows), -1)
    for k in range(6):
        tri_side[np.all(on_side[tris_unit[side_rows], k], axis=1)] = k
    if np.any(tri_side < 0):
        raise MonolayerError("a lateral triangle of the cell lies on no single side of the hexagon")
    index_of = {tuple(a): c for c, a in enumerate(axial.tolist())}
    step = [(1, 0), (0, 1), (-1, 1), (-1, 0), (0, -1), (1, -1)]  # neighbour across side k
    edges, pair_a, pair_b, pair_edge, pair_pos = [], [], [], [], []
    shared_tri = np.zeros((n_cells, len(side_rows)), dtype=bool)
    for c, (i, j) in enumerate(axial.tolist()):
        for k in range(6):
            nb = index_of.get((i + step[k][0], j + step[k][1]))
            if nb is None:
                continue
            shared_tri[c, tri_side == k] = True
            if nb < c:
                continue  # each edge once, from its lower cell
            mine, image = opposite_side_nodes(p_unit, on_side, k, edge_um)
            edges.append((c, nb, k))
            pair_a.append(c * n_unit + mine)
            pair_b.append(nb * n_unit + image)
            pair_pos.append(position_along_side(p_unit[mine], k, edge_um))
            pair_edge.append(np.full(len(mine), len(edges) - 1))
    # rings >= 1: every cell has a neighbour, so there are edges
    pair_a, pair_b, pair_edge, pair_pos = (np.concatenate(x) for x in (pair_a, pair_b, pair_edge, pair_pos))

    # --- node numbering: tied merges each identified class into its smallest member ----------
    n_all = n_cells * n_unit
    rep = _smallest_of_class(n_all, np.column_stack([pair_a, pair_b])) if junction == "tied" else np.arange(n_all)
    keep, new = np.unique(rep, return_inverse=True)
    new = new.reshape(-1)
    stretch = elongation_matrix(elongation)
    points = _translated(p_unit, centres)[keep] @ stretch.T

    def tiled(conn):
        conn = np.asarray(conn, np.int64)
        return new[_copies(conn, n_cells, n_unit).reshape(-1, conn.shape[1])]

    def per_cell(arr):
        return np.repeat(np.arange(n_cells, dtype=np.int32), len(arr))

    face = np.tile(face_unit, n_cells).astype(np.int32)
    for c in range(n_cells):
        face[c * len(face_unit) + side_rows[shared_tri[c]]] = MONOLAYER_FACE_IDS["junction"]
    surface_tris = tiled(tris_unit)
    anchors = np.asarray(unit["anchor_nodes"], np.int64)
    anchor_all = np.where(anchors[None] >= 0, _copies(anchors, n_cells, n_unit), -1)
    mesh = {
        "points_um": points,
        "tets": tiled(unit["tets"]),
        "tet_region": np.tile(np.asarray(unit["tet_region"]), n_cells),
        "tet_cell": per_cell(unit["tets"]),
        "surface_tris": surface_tris,
        "surface_tri_face": face,
        "surface_tri_cell": per_cell(tris_unit),
        "nucleus_surface_tris": tiled(unit["nucleus_surface_tris"]),
        "nucleus_tri_cell": per_cell(unit["nucleus_surface_tris"]),
        "face_names": np.array(json.dumps({str(v): k for k, v in MONOLAYER_FACE_IDS.items()})),
        "model": np.array("monolayer"),
        "order": np.asarray(unit["order"]),
        "cell_centres_um": centres @ stretch[:2, :2].T,
        "lattice_axial": axial,
        # the topology's node i of cell c: that cell's copy of the unit's anchor node (-1: none)
        "anchor_nodes": np.where(anchor_all >= 0, new[np.maximum(anchor_all, 0)], -1).reshape(-1),
    }

    # --- junctions: node pairs after numbering, shares of the face of cell a, normals ------
    node_a, node_b = new[pair_a], new[pair_b]
    weight = np.zeros(len(node_a))
    for e, (c, _, k) in enumerate(edges):
        tri = surface_tris[c * len(face_unit) + side_rows[tri_side == k]]
        rows = pair_edge == e
        weight[rows] = hrz_face_weights_um2(points, tri)[node_a[rows]]
    normals = elongated_side_normals([k for (_, _, k) in edges], elongation)
    mesh.update({
        "junction_node_a": node_a, "junction_node_b": node_b, "junction_edge": pair_edge,
        "junction_weight_um2": weight, "junction_normal": normals[pair_edge], "junction_position": pair_pos,
        "junction_cells": np.array([(a, b) for a, b, _ in edges], np.int64),
        "junction_side": np.array([k for _, _, k in edges], np.int64),
    })
    return mesh


def lattice_vectors_um(edge_um: float, elongation: float = 1.0) -> np.ndarray:
    """(3, 3) the lattice translations L_k = 2 r_i d_k (k = 0, 1, 2, z = 0) from a cell to its
    neighbour across side k, mapped by the elongation (L_2 = L_1 - L_0)."""
    inradius = 0.5 * np.sqrt(3.0) * edge_um
    plan = 2.0 * inradius * side_normals()[:3]
    return np.column_stack([plan, np.zeros(3)]) @ elongation_matrix(elongation).T


def periodic_unit(unit: dict, edge_um: float, elongation: float, junction: str) -> dict:
    """One cell that stands for the infinite layer (`geometry.monolayer.boundary: periodic`): the
    periodic cell mesh `unit` mapped by the elongation, with the same arrays as `tile_monolayer`
    for one cell.  Its side k (k = 0, 1, 2) is joined to its periodic image, side k + 3 of the
    same cell moved by L_k (`lattice_vectors_um`): the three junctions of a cell of the infinite
    layer (its other three are its neighbours').  Per node pair, `junction_node_a` is on side k
    and `junction_node_b` is its image on side k + 3 (X_a = X_b + L_k); tied, they are tied by
    the periodic constraints (`fem.periodic`, built by the job from `periodic_*`), springs, by
    springs across the seam.  Added: `periodic_slave_nodes` / `periodic_master_nodes` /
    `periodic_pair` (the side pair k of each node pair) and `periodic_lattice_um` (3, 3).
    Raises `MonolayerError` naming the two sides if the mesh is not periodic."""
    if junction not in JUNCTION_READINGS:
        raise ValueError(f"unknown junction reading {junction!r}; choose one of {', '.join(JUNCTION_READINGS)}")
    stretch = elongation_matrix(elongation)
    p_unit = np.asarray(unit["points_um"], float)
    points = p_unit @ stretch.T
    tris = np.asarray(unit["surface_tris"], np.int64)
    face = np.asarray(unit["surface_tri_face"]).astype(np.int32).copy()
    on_side = side_of_points(p_unit, edge_um)
    side_rows = np.flatnonzero(face == MONOLAYER_FACE_IDS["side"])
    face[side_rows] = MONOLAYER_FACE_IDS["junction"]  # every lateral face is a junction with the image
    lattice = lattice_vectors_um(edge_um, elongation)
    pairs = [opposite_side_nodes(p_unit, on_side, k, edge_um) for k in range(3)]
    node_a = np.concatenate([mine for mine, _ in pairs])
    node_b = np.concatenate([image for _, image in pairs])
    pair_edge = np.concatenate([np.full(mine.size, k) for k, (mine, _) in enumerate(pairs)])
    pos = np.concatenate([position_along_side(p_unit[mine], k, edge_um) for k, (mine, _) in enumerate(pairs)])
    weight = np.zeros(len(node_a))
    for k in range(3):
        on_k = np.all(on_side[tris[side_rows], k], axis=1)
        rows = pair_edge == k
        weight[rows] = hrz_face_weights_um2(points, tris[side_rows[on_k]])[node_a[rows]]
    normals = elongated_side_normals(range(3), elongation)
    return {
        "points_um": points,
        "tets": np.asarray(unit["tets"], np.int64),
        "tet_region": np.asarray(unit["tet_region"]),
        "tet_cell": np.zeros(len(unit["tets"]), np.int32),
        "surface_tris": tris,
        "surface_tri_face": face,
        "surface_tri_cell": np.zeros(len(tris), np.int32),
        "nucleus_surface_tris": np.asarray(unit["nucleus_surface_tris"], np.int64),
        "nucleus_tri_cell": np.zeros(len(unit["nucleus_surface_tris"]), np.int32),
        "face_names": np.array(json.dumps({str(v): k for k, v in MONOLAYER_FACE_IDS.items()})),
        "model": np.array("monolayer"),
        "order": np.asarray(unit["order"]),
        "cell_centres_um": np.zeros((1, 2)),
        "lattice_axial": np.zeros((1, 2), np.int64),
        "anchor_nodes": np.asarray(unit["anchor_nodes"], np.int64),
        "junction_node_a": node_a, "junction_node_b": node_b, "junction_edge": pair_edge,
        "junction_weight_um2": weight, "junction_normal": normals[pair_edge], "junction_position": pos,
        "junction_cells": np.zeros((3, 2), np.int64), "junction_side": np.arange(3, dtype=np.int64),
        "periodic_slave_nodes": node_a, "periodic_master_nodes": node_b, "periodic_pair": pair_edge,
        "periodic_lattice_um": lattice, "boundary": np.array("periodic"),
    }


def tile_topology(topology: dict, centres_um: np.ndarray, elongation: float) -> dict:
    """One cell's topology dict (`frame.topology.Topology.to_dict`) copied to every centre and
    mapped by the elongation: node ids of cell c are offset by c x (nodes of one cell); every
    family gets a `cell` list beside its `elements`."""
    coords = np.asarray(topology["nodes"]["coordinates_um"], float)
    n_topo, n_cells = len(coords), len(centres_um)
    tiled_coords = _translated(coords, centres_um) @ elongation_matrix(elongation).T
    families = {}
    for fam, spec in topology["families"].items():
        conn = np.asarray(spec["elements"], np.int64).reshape(-1, 2)
        out = {"elements": _copies(conn, n_cells, n_topo).reshape(-1, 2).tolist(),
               "cell": np.repeat(np.arange(n_cells), len(conn)).tolist()}
        if "filament" in spec:
            fil = np.asarray(spec["filament"], np.int64)
            out["filament"] = _copies(fil, n_cells, int(fil.max()) + 1 if fil.size else 0).reshape(-1).tolist()
        families[fam] = out
    fa = np.asarray(topology["focal_adhesions"], np.int64)
    return {
        "model": "monolayer",
        "unit_model": topology["model"],
        "units": topology.get("units", {"length": "um"}),
        "nodes": {"coordinates_um": tiled_coords.tolist(), "kind": list(topology["nodes"]["kind"]) * n_cells,
                  "cell": np.repeat(np.arange(n_cells), n_topo).tolist()},
        "focal_adhesions": _copies(fa, n_cells, n_topo).reshape(-1).tolist(),
        "families": families,
        "counts": {k: v * n_cells for k, v in topology.get("counts", {}).items()},
        "rules": topology.get("rules", {}),
        "cells": n_cells,
    }
