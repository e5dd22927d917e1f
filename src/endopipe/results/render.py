"""Pictures of a run's VTU output for the report (PNG, matplotlib, Agg backend).

Reads the files written by `endopipe.job.vtu.write_state_vtu` (reference coordinates, point data
``displacement_um``, per-cell ``region`` 1 cytoplasm, 2 nucleus, 3 membrane, 4-7 AF/AB/IF/MT)
and draws:

- `render_nucleus_strain`: the nucleus outer surface coloured by a principal logarithmic strain
  of its elements, an oblique view and the view along y (x-z plane);
- `render_cytoplasm_shear`: the cytoplasm's shear strain on the vertical section through the
  cell centre;
- `render_model_overview`: the undeformed cell, its nucleus and its cytoskeleton;
- `render_run_figures`: the standard set of one run (``python -m endopipe.results.render RUN_DIR OUT_DIR CASE``).

Lengths in um.  The flat and dome cells are 0.5 um thick and 25 um wide: for such slabs the
vertical axis is drawn exaggerated (the factor is written in the title and the z-axis label).
Figures are built on `matplotlib.figure.Figure` with an Agg canvas (no pyplot state), so calls
do not interfere, and the output depends only on the input file.

Quadratic tetrahedra (tetra10) and triangles (triangle6) are drawn with their mid-side nodes:
each face as four sub-triangles, each tetrahedron cut as its eight linear sub-tetrahedra, all
carrying the element's value.
"""
from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REGIONS = {"cytoplasm": 1, "nucleus": 2, "membrane": 3, "AF": 4, "AB": 5, "IF": 6, "MT": 7}
FAMILY_COLOURS = {"AF": "tab:red", "AB": "tab:orange", "IF": "tab:green", "MT": "tab:blue"}
STRAIN_FIELDS = ("eps1_log_max", "eps3_log_min")
SHEAR_FIELD = "shear_strain_xz_abs_max"
FIELD_DESCRIPTIONS = {
    "eps1_log_max": "largest principal log strain (element max)",
    "eps3_log_min": "smallest principal log strain (element min)",
    SHEAR_FIELD: "shear strain |γxz| (element max)",
}
FIELD_UNITS = {"eps1_log_max": "logarithmic strain, -", "eps3_log_min": "logarithmic strain, -",
               SHEAR_FIELD: "rad", "J": "-", "force_pN": "pN", "strain": "-"}
CMAP = "viridis"
NAN_COLOUR = (0.75, 0.75, 0.75, 1.0)
NUCLEUS_COLOUR = "#b39ddb"  # the nucleus in the overview (no field)
FIGSIZE_IN = (9.0, 4.2)  # 900 x 420 px at DPI
DPI = 100
SLAB_EXAGGERATION = 10.0
OBLIQUE = (22.0, -58.0)  # elevation, azimuth (degrees) of the oblique views

# local corner indices of the four faces of a tetrahedron, and the corner opposite each
TET_FACES = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]])
TET_OPPOSITE = np.array([0, 1, 2, 3])
# VTK/meshio tetra10: nodes 4..9 sit on the edges 01, 12, 02, 03, 13, 23
_TET10_MID = np.full((4, 4), -1)
for _k, (_a, _b) in enumerate([(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]):
    _TET10_MID[_a, _b] = _TET10_MID[_b, _a] = 4 + _k
# tetra10 as eight linear tetrahedra: four corner tets and the inner octahedron split along 6-8
TET10_SUBTETS = np.array([[0, 4, 6, 7], [4, 1, 5, 8], [6, 5, 2, 9], [7, 8, 9, 3],
                          [6, 8, 4, 5], [6, 8, 5, 9], [6, 8, 9, 7], [6, 8, 7, 4]])
# VTK/meshio triangle6: nodes 3, 4, 5 on the edges 01, 12, 20 -> four sub-triangles
TRI6_SUBTRIS = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])
_TET_EDGES = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]])
_AXES = {"x": 0, "y": 1, "z": 2}


# ---------------------------------------------------------------------------------------------
# reading


@dataclass
class VtuCells:
    """One VTU state: nodes, displacements and the cells of every type with their region and fields."""

    path: Path
    x0: np.ndarray  # (n, 3) reference coordinates, um
    u: np.ndarray  # (n, 3) displacement, um
    blocks: list  # [(cell type, conn (m, k), region (m,), {field: (m,) values})]

    @property
    def fields(self) -> list[str]:
        names = []
        for _t, _c, _r, data in self.blocks:
            names += [k for k in data if k not in names]
        return names

    def positions(self, deformed: bool = True) -> np.ndarray:
        return self.x0 + self.u if deformed else self.x0

    def cells(self, regions, types) -> tuple[str | None, np.ndarray, dict]:
        """Cells of the given region ids among blocks of the given types: (type, conn, fields).

        All selected cells must share one type (e.g. all tetra10); type None if there are none.
        """
        regions = np.atleast_1d(regions)
        chosen = []
        for ctype, conn, region, data in self.blocks:
            if ctype in types:
                sel = np.isin(region, regions)
                if sel.any():
                    chosen.append((ctype, conn[sel], region[sel], {k: v[sel] for k, v in data.items()}))
        if not chosen:
            return None, np.zeros((0, 0), dtype=np.int64), {"region": np.zeros(0, dtype=int)}
        kinds = {c[0] for c in chosen}
        if len(kinds) > 1:
            raise ValueError(f"{self.path}: regions {regions.tolist()} mix cell types {sorted(kinds)}; "
                             "expected one type per set")
        fields = {"region": np.concatenate([c[2] for c in chosen])}
        for k in chosen[0][3]:
            fields[k] = np.concatenate([c[3][k] for c in chosen])
        return chosen[0][0], np.concatenate([c[1] for c in chosen]), fields

    def tets(self, regions) -> tuple[np.ndarray, dict]:
        _t, conn, fields = self.cells(regions, ("tetra", "tetra10"))
        return conn, fields

    def field(self, name: str, regions) -> np.ndarray:
        """Per-element values of cell field `name` on the tetrahedra of `regions` (ValueError if absent)."""
        if name not in self.fields:
            raise ValueError(f"{self.path}: cell field {name!r} is not in the file; it has: "
                             f"{', '.join(f for f in self.fields if f != 'region')}")
        _conn, fields = self.tets(regions)
        return np.asarray(fields[name], float)


def read_vtu(vtu_path) -> VtuCells:
    """Read a state VTU (see `endopipe.job.vtu`): every cell block with its ``region`` and cell fields."""
    import meshio

    path = Path(vtu_path)
    if not path.is_file():
        raise FileNotFoundError(f"no VTU file at {path}")
    mesh = meshio.read(path)
    x0 = np.asarray(mesh.points, float)
    if "displacement_um" in mesh.point_data:
        u = np.asarray(mesh.point_data["displacement_um"], float).reshape(x0.shape)
    else:
        u = np.zeros_like(x0)
    if "region" not in mesh.cell_data:
        raise ValueError(f"{path}: no cell data 'region' (not a state file written by endopipe.job.vtu)")
    blocks = []
    for i, block in enumerate(mesh.cells):
        n_cells = len(block.data)
        # one value per cell, or one row per cell for multi-component fields (the stress tensor)
        data = {k: (np.asarray(v[i]).ravel() if np.asarray(v[i]).size == n_cells
                    else np.asarray(v[i]).reshape(n_cells, -1))
                for k, v in mesh.cell_data.items() if k != "region"}
        blocks.append((block.type, np.asarray(block.data, np.int64),
                       np.asarray(mesh.cell_data["region"][i]).astype(int).ravel(), data))
    return VtuCells(path, x0, u, blocks)


def run_labels(vtu_path, run=None) -> dict:
    """model / case / variant / state of a file .../runs/{model}/{case}/{variant}/{state}.vtu.

    run: (model, case, variant) to use instead of the path's; None entries where neither says.
    """
    p = Path(vtu_path)
    parts = p.resolve().parts
    labels = {"model": None, "case": None, "variant": None, "state": p.stem}
    if run is not None:
        labels.update(zip(("model", "case", "variant"), run))
    elif len(parts) >= 5 and parts[-5] == "runs":
        labels.update(model=parts[-4], case=parts[-3], variant=parts[-2])
    return labels


def _title_head(vtu_path, run=None) -> str:
    lab = run_labels(vtu_path, run)
    if lab["model"] is None:
        return f"{Path(vtu_path).name}, {lab['state']} state"
    return f"{lab['model']} / {lab['case']} / {lab['variant']}, {lab['state']} state"


# ---------------------------------------------------------------------------------------------
# geometry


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
    opposite = np.tile(TET_OPPOSITE, m)[once]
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
    lab, lbc, lca = _TET10_MID[a, b], _TET10_MID[b, c], _TET10_MID[c, a]
    loc = np.stack([np.stack(s, axis=1) for s in ((a, lab, lca), (lab, b, lbc), (lca, lbc, c), (lab, lbc, lca))],
                   axis=1)  # (f, 4, 3)
    tris = np.take_along_axis(tets[owner][:, None, :].repeat(4, axis=1), loc, axis=2)
    return tris.reshape(-1, 3), np.repeat(owner, 4)


def _membrane_triangles(conn) -> np.ndarray:
    conn = np.asarray(conn, np.int64)
    if conn.shape[1] == 6:
        return conn[:, TRI6_SUBTRIS].reshape(-1, 3)
    return conn[:, :3]


def _linear_subtets(tets) -> tuple[np.ndarray, np.ndarray]:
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
    ia, ib = _TET_EDGES[:, 0], _TET_EDGES[:, 1]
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
    edges = np.array([[0, 1], [1, 2], [2, 0]])
    da, db = d[:, edges[:, 0]], d[:, edges[:, 1]]
    cut = da * db < 0
    rows = np.flatnonzero(cut.sum(axis=1) == 2)
    if not len(rows):
        return np.zeros((0, 2, 3))
    order = np.argsort(~cut[rows], axis=1, kind="stable")[:, :2]
    e = edges[order]  # (k, 2, 2)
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


def _cell_points(cells: VtuCells) -> np.ndarray:
    conn, _f = cells.tets([REGIONS["cytoplasm"], REGIONS["nucleus"]])
    return cells.x0[np.unique(conn)] if conn.size else cells.x0


def _exaggeration_note(exag: float) -> str:
    return f"z exaggerated ×{exag:g}" if exag != 1.0 else ""


# ---------------------------------------------------------------------------------------------
# drawing helpers


def _new_figure(size_in=FIGSIZE_IN):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, out_png) -> Path:
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=DPI, metadata={"Software": None})
    fig.clear()
    return out


def _view_vector(elev: float, azim: float) -> np.ndarray:
    """Unit vector from the scene towards an (orthographic) viewer at elevation/azimuth (degrees)."""
    e, a = np.deg2rad(elev), np.deg2rad(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _unit_normals(verts_scaled) -> np.ndarray:
    n = np.cross(verts_scaled[:, 1] - verts_scaled[:, 0], verts_scaled[:, 2] - verts_scaled[:, 0])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def _shade(rgba, normals, view, strength: float = 0.35) -> np.ndarray:
    """Lambert shading with a light above-left of the viewer, keeping colours close to the colour bar."""
    light = view + np.array([-0.3, 0.2, 0.6])
    light /= np.linalg.norm(light)
    lam = np.clip(normals @ light, 0.0, 1.0)
    out = np.array(rgba, float)
    out[:, :3] *= (1.0 - strength) + strength * lam[:, None]
    return out


def _visible(verts, scale, view):
    """Faces turned towards the viewer, far ones first (painter's order), and their unit normals."""
    vs = verts * scale
    normals = _unit_normals(vs)
    keep = np.flatnonzero(normals @ view > 0.0)
    depth = vs[keep].mean(axis=1) @ view
    keep = keep[np.argsort(depth, kind="stable")]
    return keep, normals[keep]


def _axes3d(fig, rect, lo, hi, exag, elev, azim):
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3d projection)

    ax = fig.add_axes(rect, projection="3d", proj_type="ortho", computed_zorder=False)
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ext = np.maximum(hi - lo, 1e-9)
    ax.set_box_aspect((ext[0], ext[1], ext[2] * exag), zoom=1.04)
    from matplotlib.ticker import MaxNLocator

    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_major_locator(MaxNLocator(4 if name != "z" or exag == 1 else 2))
        axis.set_tick_params(labelsize=7, pad=0)
    ax.set_xlabel("x (µm)", fontsize=8, labelpad=-4)
    ax.set_ylabel("y (µm)", fontsize=8, labelpad=-4)
    ax.set_zlabel("z (µm)" + (f" ×{exag:g}" if exag != 1 else ""), fontsize=8, labelpad=-4)
    for pane in (ax.xaxis.pane, ax.yaxis.pane, ax.zaxis.pane):
        pane.set_facecolor((0.96, 0.96, 0.96, 1.0))
    return ax


def _axes2d(fig, rect, lo, hi, h, v, exag, pad=0.04):
    ax = fig.add_axes(rect)
    names = "xyz"
    span = np.maximum(hi - lo, 1e-9)
    ax.set_xlim(lo[h] - pad * span[h], hi[h] + pad * span[h])
    ax.set_ylim(lo[v] - pad * span[v], hi[v] + pad * span[v])
    ax.set_aspect(exag if v == 2 else 1.0)
    ax.set_xlabel(f"{names[h]} (µm)", fontsize=8)
    ax.set_ylabel(f"{names[v]} (µm)" + (f" ×{exag:g}" if v == 2 and exag != 1 else ""), fontsize=8)
    ax.tick_params(labelsize=7)
    return ax


def _colourbar(fig, ax, norm, cmap, label, extend="neither"):
    """Vertical colour bar right of the (aspect-adjusted) axes `ax`, as tall as it (at least 45 %)."""
    from matplotlib.cm import ScalarMappable

    ax.apply_aspect()
    pos = ax.get_position()
    x0 = min(pos.x1 + 0.025, 0.895)
    height = max(pos.height, 0.45)
    y0 = pos.y0 + 0.5 * (pos.height - height)
    cax = fig.add_axes([x0, y0, 0.017, height])
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax, extend=extend)
    cb.set_label(label, fontsize=8)
    cb.ax.tick_params(labelsize=7)
    return cb


def _extend(values, lo, hi) -> str:
    """Colour-bar arrows for values outside fixed colour limits."""
    finite = values[np.isfinite(values)]
    below, above = bool((finite < lo).any()), bool((finite > hi).any())
    return {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}[(below, above)]


def _field_colours(values, norm, cmap) -> np.ndarray:
    rgba = np.asarray(cmap(norm(np.where(np.isfinite(values), values, norm.vmin))), float)
    rgba[~np.isfinite(values)] = NAN_COLOUR
    return rgba


def _draw_surface_3d(ax, verts, rgba, scale, elev, azim, zorder=1, alpha=1.0, edge=None, lw=0.25):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    view = _view_vector(elev, azim)
    keep, normals = _visible(verts, scale, view)
    colours = _shade(rgba[keep], normals, view)
    colours[:, 3] = alpha
    coll = Poly3DCollection(verts[keep], facecolors=colours, edgecolors=colours if edge is None else edge,
                            linewidths=lw, zorder=zorder)
    ax.add_collection3d(coll, autolim=False)
    return keep


def _draw_surface_2d(ax, verts, rgba, scale, h, v, toward_viewer, zorder=1, alpha=1.0, edge=None, lw=0.25):
    """Orthographic view along the remaining axis; toward_viewer: unit vector from the scene to the viewer."""
    from matplotlib.collections import PolyCollection

    keep, normals = _visible(verts, scale, toward_viewer)
    colours = _shade(rgba[keep], normals, toward_viewer)
    colours[:, 3] = alpha
    coll = PolyCollection(verts[keep][:, :, [h, v]], facecolors=colours,
                          edgecolors=colours if edge is None else edge, linewidths=lw, zorder=zorder)
    ax.add_collection(coll)
    return keep


def _clim(values, clim, what):
    if clim is not None:
        lo, hi = float(clim[0]), float(clim[1])
        if not hi >= lo:
            raise ValueError(f"clim must be (low, high) with low <= high, got {clim!r}")
        return lo, hi
    finite = values[np.isfinite(values)]
    if not finite.size:
        raise ValueError(f"{what} has no finite values")
    return float(finite.min()), float(finite.max())


def _range_text(what, field, values, clim, lo, hi) -> str:
    finite = values[np.isfinite(values)]
    text = f"{what}: {field} from {finite.min():.3g} to {finite.max():.3g}" if finite.size else f"{what}: no {field}"
    return text + ("" if clim is None else f"; colour limits fixed at {lo:.3g} … {hi:.3g}")


def _norm(lo, hi):
    from matplotlib.colors import Normalize

    if hi <= lo:  # a constant field: a small symmetric range so the colour bar can be drawn
        w = max(abs(lo), 1.0) * 1e-6
        return Normalize(lo - w, hi + w)
    return Normalize(lo, hi)


# ---------------------------------------------------------------------------------------------
# public pictures


def render_nucleus_strain(vtu_path, field, out_png, *, title=None, deformed=True, clim=None,
                          z_exag=None, cmap=CMAP, run=None) -> tuple[float, float]:
    """Picture of the nucleus outer surface coloured by the element values of `field`.

    The surface is the set of faces used by exactly one nucleus (region 2) tetrahedron, drawn in
    the deformed configuration (x + displacement; the reference one with deformed=False), each
    face in the colour of its tetrahedron's value.  Left: oblique 3D view; right: the view along
    y (x-z plane; compression and tension act along z, shear along x).  Equal scaling in x, y, z,
    except for slabs whose z is exaggerated (z_exag, default `z_exaggeration` of the cell; written
    in the title).  clim: colour limits (low, high); None: min and max of `field` over all
    nucleus elements.  Returns the colour limits used.  ValueError if `field` is not in the file.
    """
    from matplotlib import colormaps

    cells = read_vtu(vtu_path)
    values = cells.field(field, REGIONS["nucleus"])
    conn, _f = cells.tets(REGIONS["nucleus"])
    if not len(conn):
        raise ValueError(f"{vtu_path}: no nucleus (region {REGIONS['nucleus']}) tetrahedra")
    lo, hi = _clim(values, clim, f"{vtu_path}: field {field!r} on the nucleus")
    norm, cm = _norm(lo, hi), colormaps[cmap]
    exag = z_exaggeration(_cell_points(cells)) if z_exag is None else float(z_exag)
    scale = np.array([1.0, 1.0, exag])

    x = cells.positions(deformed)
    tris, owner = surface_triangles(conn, cells.x0)
    verts = x[tris]
    rgba = _field_colours(values[owner], norm, cm)
    used = x[np.unique(conn)]
    lo_x, hi_x = used.min(axis=0), used.max(axis=0)
    pad = 0.03 * (hi_x - lo_x).max()
    lo_x, hi_x = lo_x - pad * np.array([1, 1, 1 / exag]), hi_x + pad * np.array([1, 1, 1 / exag])

    fig = _new_figure()
    elev, azim = OBLIQUE
    ax = _axes3d(fig, [-0.015, 0.07, 0.50, 0.77], lo_x, hi_x, exag, elev, azim)
    _draw_surface_3d(ax, verts, rgba, scale, elev, azim)
    ax.set_title("oblique view", fontsize=9, pad=0)
    ax2 = _axes2d(fig, [0.575, 0.16, 0.295, 0.68], lo_x, hi_x, 0, 2, exag)
    _draw_surface_2d(ax2, verts, rgba, scale, 0, 2, np.array([0.0, -1.0, 0.0]))
    ax2.set_title("side view along +y (x-z plane)", fontsize=9)
    _colourbar(fig, ax2, norm, cm, f"{field} ({FIELD_UNITS.get(field, '-')})", extend=_extend(values, lo, hi))
    state = "deformed" if deformed else "reference configuration"
    head = title if title is not None else (f"{_title_head(vtu_path, run)} ({state}): nucleus surface, "
                                            f"{FIELD_DESCRIPTIONS.get(field, field)}")
    note = _exaggeration_note(exag)
    fig.suptitle(head + (f"\n{note}" if note and "exaggerat" not in head else ""), fontsize=10, y=0.985)
    fig.text(0.99, 0.015, _range_text("nucleus elements", field, values, clim, lo, hi),
             ha="right", va="bottom", fontsize=7, color="0.3")
    _save(fig, out_png)
    return lo, hi


def render_cytoplasm_shear(vtu_path, out_png, *, plane_axis="y", plane_position_um=None, field=SHEAR_FIELD,
                           title=None, deformed=True, clim=None, z_exag=None, show_reference=True,
                           show_nucleus_field=False, cmap=CMAP, run=None) -> tuple[float, float]:
    """Cytoplasm shear strain on the vertical section through the cell centre.

    The section is the material plane y = y_centre (plane_axis 'y'; 'x' gives x = x_centre) of
    the reference configuration (y_centre: middle of the cell's extent, or plane_position_um),
    drawn deformed and seen along the plane's normal.  Every cytoplasm tetrahedron cut by it
    (tetra10 as its eight linear sub-tetrahedra) draws its cut polygon in the colour of its
    `field` value; the nucleus section is grey with a dark outline (coloured too with
    show_nucleus_field), the cell outline black, the undeformed outline dashed.  z exaggerated for
    slabs (in the title).  clim None: min and max of `field` over all cytoplasm elements (and the
    nucleus ones with show_nucleus_field).  Returns the colour limits used.
    """
    from matplotlib import colormaps
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if plane_axis not in ("x", "y"):
        raise ValueError(f"plane_axis must be 'x' or 'y' (a vertical section), got {plane_axis!r}")
    axis = _AXES[plane_axis]
    h = 1 - axis  # the horizontal axis seen: x for a y-section, y for an x-section
    cells = read_vtu(vtu_path)
    cyto_vals = cells.field(field, REGIONS["cytoplasm"])
    nuc_vals = cells.field(field, REGIONS["nucleus"])
    cyto, _f = cells.tets(REGIONS["cytoplasm"])
    nuc, _f = cells.tets(REGIONS["nucleus"])
    if not len(cyto):
        raise ValueError(f"{vtu_path}: no cytoplasm (region {REGIONS['cytoplasm']}) tetrahedra")
    ranged = np.concatenate([cyto_vals, nuc_vals]) if show_nucleus_field else cyto_vals
    lo, hi = _clim(ranged, clim, f"{vtu_path}: field {field!r} on the cytoplasm")
    norm, cm = _norm(lo, hi), colormaps[cmap]
    pts = _cell_points(cells)
    exag = z_exaggeration(pts) if z_exag is None else float(z_exag)
    centre = 0.5 * (pts[:, axis].min() + pts[:, axis].max()) if plane_position_um is None else float(plane_position_um)
    # a plane through mesh nodes would give degenerate cuts: nudge it by a negligible length
    span = float((pts.max(axis=0) - pts.min(axis=0)).max())
    cut_at = centre + 1e-7 * span
    x0, x = cells.x0, cells.positions(deformed)

    def cut(tets, values):
        sub, src = _linear_subtets(tets)
        polys, rows = section_polygons(sub, x0, x, axis, cut_at)
        return polys, values[src[rows]]

    all_tets = np.concatenate([cyto, nuc]) if len(nuc) else cyto
    outer = surface_triangles(all_tets)[0]
    seg_def = section_segments(outer, x0, x, axis, cut_at)
    seg_ref = section_segments(outer, x0, x0, axis, cut_at)
    both = np.concatenate([seg_def, seg_ref] if show_reference else [seg_def]).reshape(-1, 3)
    if not len(both):
        raise ValueError(f"{vtu_path}: the plane {plane_axis} = {centre:g} um does not cut the cell")
    lo_x, hi_x = both.min(axis=0), both.max(axis=0)
    # figure height to fit the section (slabs are wide and low): 900 px wide, 260..420 px high
    width_in, top_in, bottom_in = FIGSIZE_IN[0] * 0.76, 0.85, 0.62
    span = np.maximum(hi_x - lo_x, 1e-9) * 1.06
    height_in = float(np.clip(width_in * span[2] * exag / span[h] + top_in + bottom_in, 2.6, FIGSIZE_IN[1]))
    fig = _new_figure((FIGSIZE_IN[0], height_in))
    ax = _axes2d(fig, [0.07, bottom_in / height_in, 0.76, 1.0 - (top_in + bottom_in) / height_in], lo_x, hi_x,
                 h, 2, exag, pad=0.03)
    polys, vals = cut(cyto, cyto_vals)
    ax.add_collection(PolyCollection(polys[:, :, [h, 2]], facecolors=_field_colours(vals, norm, cm),
                                     edgecolors="face", linewidths=0.3, zorder=1))
    handles = []
    if len(nuc):
        npolys, nvals = cut(nuc, nuc_vals)
        if len(npolys):
            face = _field_colours(nvals, norm, cm) if show_nucleus_field else "0.82"
            ax.add_collection(PolyCollection(npolys[:, :, [h, 2]], facecolors=face, edgecolors="face",
                                             linewidths=0.3, zorder=2))
        nseg = section_segments(surface_triangles(nuc)[0], x0, x, axis, cut_at)
        ax.add_collection(LineCollection(nseg[:, :, [h, 2]], colors="0.15", linewidths=1.0, zorder=4))
        handles.append(Patch(facecolor="0.82" if not show_nucleus_field else "none", edgecolor="0.15",
                             label="nucleus"))
    ax.add_collection(LineCollection(seg_def[:, :, [h, 2]], colors="k", linewidths=1.0, zorder=4))
    handles.append(Line2D([], [], color="k", lw=1.0, label="cell (deformed)" if deformed else "cell"))
    if show_reference and deformed:
        ax.add_collection(LineCollection(seg_ref[:, :, [h, 2]], colors="0.35", linewidths=0.8,
                                         linestyles=(0, (3, 2)), zorder=3))
        handles.append(Line2D([], [], color="0.35", lw=0.8, ls=(0, (3, 2)), label="cell (undeformed)"))
    ax.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=len(handles), fontsize=7,
              frameon=False, borderaxespad=0.2, handlelength=1.8)
    what = "cytoplasm and nucleus" if show_nucleus_field else "cytoplasm"
    _colourbar(fig, ax, norm, cm, f"{field} ({FIELD_UNITS.get(field, '-')})",
               extend=_extend(ranged, lo, hi))
    fig.text(0.99, 0.015, _range_text(f"{what} elements", field, ranged, clim, lo, hi),
             ha="right", va="bottom", fontsize=7, color="0.3")
    state = "deformed" if deformed else "reference configuration"
    head = title if title is not None else (f"{_title_head(vtu_path, run)} ({state}): {what} "
                                            f"{FIELD_DESCRIPTIONS.get(field, field)}, "
                                            f"section {plane_axis} = {centre:.2f} µm")
    note = _exaggeration_note(exag)
    fig.suptitle(head + (f"\n{note}" if note and "exaggerat" not in head else ""), fontsize=10,
                 y=1.0 - 0.05 / height_in, va="top")
    _save(fig, out_png)
    return lo, hi


def render_model_overview(vtu_path, out_png, *, title=None, z_exag=None, run=None) -> Path:
    """The undeformed cell: its surface (translucent), the nucleus and the cytoskeleton lines by family.

    AF red, AB orange, IF green, MT blue.  Left: oblique 3D view (z exaggerated for slabs, in the
    title); right: top view (seen from +z).
    Lines behind the nucleus are drawn before it, those in front after it (in each view).
    The membrane's triangles are the surface; without a membrane block, the boundary of all
    tetrahedra.  Returns the PNG path.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    cells = read_vtu(vtu_path)
    x = cells.x0
    pts = _cell_points(cells)
    exag = z_exaggeration(pts) if z_exag is None else float(z_exag)
    scale = np.array([1.0, 1.0, exag])
    _t, mem, _f = cells.cells(REGIONS["membrane"], ("triangle", "triangle6"))
    if len(mem):
        skin = _membrane_triangles(mem)
        # orient outward: away from the cell's centre of mass (cells are star-shaped about it)
        c = pts.mean(axis=0)
        n = np.cross(x[skin[:, 1]] - x[skin[:, 0]], x[skin[:, 2]] - x[skin[:, 0]])
        flip = np.einsum("ij,ij->i", n, x[skin].mean(axis=1) - c) < 0
        skin[flip] = skin[flip][:, [0, 2, 1]]
    else:
        skin = surface_triangles(cells.tets([1, 2])[0], x)[0]
    nuc, _f = cells.tets(REGIONS["nucleus"])
    nuc_tris = surface_triangles(nuc, x)[0] if len(nuc) else np.zeros((0, 3), np.int64)
    nuc_centre = x[np.unique(nuc)].mean(axis=0) if len(nuc) else pts.mean(axis=0)
    _t, lines, lfields = cells.cells([4, 5, 6, 7], ("line",))
    lregion = lfields["region"]
    families = [(name, lines[lregion == REGIONS[name]]) for name in ("AF", "AB", "IF", "MT")
                if np.any(lregion == REGIONS[name])]

    lo_x, hi_x = pts.min(axis=0), pts.max(axis=0)
    pad = 0.02 * (hi_x - lo_x).max()
    lo_x, hi_x = lo_x - pad * np.array([1, 1, 1 / exag]), hi_x + pad * np.array([1, 1, 1 / exag])
    fig = _new_figure()
    skin_rgba = np.tile([0.55, 0.6, 0.68, 1.0], (len(skin), 1))
    nuc_rgba = np.tile(np.r_[np.array([int(NUCLEUS_COLOUR[i:i + 2], 16) for i in (1, 3, 5)]) / 255, 1.0],
                       (len(nuc_tris), 1))
    widths = {"AF": 0.9, "AB": 1.6, "IF": 0.8, "MT": 1.2}

    def split_lines(conn, view):
        """Lines behind / in front of the nucleus centre seen from `view`."""
        mid = x[conn].mean(axis=1) * scale
        behind = (mid - nuc_centre * scale) @ view < 0
        return conn[behind], conn[~behind]

    def add_lines(ax, toward, conn, name, zorder):
        if not len(conn):
            return
        if toward is None:
            ax.add_collection3d(Line3DCollection(x[conn], colors=FAMILY_COLOURS[name], linewidths=widths[name],
                                                 zorder=zorder), autolim=False)
        else:
            ax.add_collection(LineCollection(x[conn][:, :, :2], colors=FAMILY_COLOURS[name],
                                             linewidths=widths[name], zorder=zorder))

    def draw(ax, toward, verts, rgba, zorder, alpha, **kw):
        if toward is None:
            return _draw_surface_3d(ax, verts, rgba, scale, elev, azim, zorder, alpha, **kw)
        return _draw_surface_2d(ax, verts, rgba, scale, 0, 1, toward, zorder, alpha, **kw)

    views = [("oblique view", None), ("top view (seen from +z)", np.array([0.0, 0.0, 1.0]))]
    elev, azim = OBLIQUE
    ax3 = _axes3d(fig, [-0.015, 0.09, 0.53, 0.78], lo_x, hi_x, exag, elev, azim)
    ax2 = _axes2d(fig, [0.62, 0.17, 0.36, 0.68], lo_x, hi_x, 0, 1, 1.0, pad=0.03)
    for (vtitle, toward), ax in zip(views, (ax3, ax2)):
        view = _view_vector(elev, azim) if toward is None else toward
        # far side of the cell surface (seen from inside: flip the triangles)
        draw(ax, toward, x[skin[:, [0, 2, 1]]], skin_rgba, 1, 0.10, edge=(0.4, 0.45, 0.5, 0.15), lw=0.3)
        fronts = []
        for name, conn in families:
            back_c, front_c = split_lines(conn, view)
            fronts.append((name, front_c))
            add_lines(ax, toward, back_c, name, 2)
        if len(nuc_tris):
            draw(ax, toward, x[nuc_tris], nuc_rgba, 3, 1.0)
        for name, front_c in fronts:
            add_lines(ax, toward, front_c, name, 4)
        draw(ax, toward, x[skin], skin_rgba, 5, 0.12, edge=(0.35, 0.4, 0.45, 0.25), lw=0.3)
        ax.set_title(vtitle, fontsize=9, pad=0 if toward is None else 4)
    counts = {name: len(conn) for name, conn in families}
    handles = [Line2D([], [], color=FAMILY_COLOURS[n], lw=widths[n] + 0.6, label=f"{n} ({counts[n]} elements)")
               for n, _c in families]
    handles += [Patch(facecolor=NUCLEUS_COLOUR, edgecolor="none", label="nucleus"),
                Patch(facecolor=(0.55, 0.6, 0.68, 0.25), edgecolor=(0.35, 0.4, 0.45, 0.6), label="cell surface")]
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=len(handles), fontsize=7,
               frameon=False)
    lab = run_labels(vtu_path, run)
    variant = f", {lab['variant']} variant" if lab["variant"] else ""
    head = title if title is not None else (f"{lab['model'] or Path(vtu_path).stem} model: cell, nucleus and "
                                            f"cytoskeleton (undeformed){variant}")
    note = _exaggeration_note(exag)
    fig.suptitle(head + (f"\n{note} in the oblique view" if note and "exaggerat" not in head else ""),
                 fontsize=10, y=0.985)
    return _save(fig, out_png)


def render_run_figures(run_dir, out_dir, case, *, model=None, variant=None) -> list[Path]:
    """The standard pictures of one run (run_dir = results/runs/{model}/{case}/{variant}).

    From final.vtu: the nucleus surface coloured by eps1_log_max and by eps3_log_min, and for
    case "shear" the cytoplasm's shear strain on the central section.  Files
    ``{model}_{case}_{variant}_nucleus_eps1.png``, ``..._nucleus_eps3.png``,
    ``..._cytoplasm_shear.png`` in out_dir; returns their paths.
    """
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    model = model or run_dir.parent.parent.name
    variant = variant or run_dir.name
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", f"{model}{case}{variant}"):
        raise ValueError(f"model / case / variant must be plain names, got {model!r} / {case!r} / {variant!r}")
    final = run_dir / "final.vtu"
    stem = f"{model}_{case}_{variant}"
    out = []
    for fld, short in (("eps1_log_max", "eps1"), ("eps3_log_min", "eps3")):
        png = out_dir / f"{stem}_nucleus_{short}.png"
        render_nucleus_strain(final, fld, png, run=(model, case, variant))
        out.append(png)
    if case == "shear":
        png = out_dir / f"{stem}_cytoplasm_shear.png"
        render_cytoplasm_shear(final, png, run=(model, case, variant))
        out.append(png)
    return out


def main(argv=None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m endopipe.results.render", description=render_run_figures.__doc__.split("\n")[0])
    p.add_argument("run_dir")
    p.add_argument("out_dir")
    p.add_argument("case")
    a = p.parse_args(argv)
    for path in render_run_figures(a.run_dir, a.out_dir, a.case):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
