"""The overview picture: the undeformed cell (translucent surface), its nucleus and its
cytoskeleton lines by family, an oblique view and the top view."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from endopipe.names import FAMILIES, REGION_IDS
from endopipe.results.pictures.canvas import (FAMILY_COLOURS, OBLIQUE, axes2d, axes3d, draw_surface_2d,
                                              draw_surface_3d, new_figure, padded_limits, save_png, view_vector)
from endopipe.results.pictures.geometry import exaggeration_note, membrane_triangles, surface_triangles, z_exaggeration
from endopipe.results.pictures.state_vtu import cell_points, read_vtu, run_labels

NUCLEUS_COLOUR = "#b39ddb"  # the nucleus in the overview (no field)
SKIN_RGBA = (0.55, 0.6, 0.68, 1.0)  # the cell surface, before its transparency
LINE_WIDTHS = {"AF": 0.9, "AB": 1.6, "IF": 0.8, "MT": 1.2}


def render_model_overview(vtu_path, out_png, *, title=None, z_exag=None, run=None) -> Path:
    """The undeformed cell: its surface (translucent), the nucleus and the cytoskeleton lines by family.

    AF red, AB orange, IF green, MT blue.  Left: oblique 3D view (z exaggerated for slabs, in the
    title); right: top view (seen from +z).
    Lines behind the nucleus are drawn before it, those in front after it (in each view).
    The membrane's triangles are the surface; without a membrane block, the boundary of all
    tetrahedra.  Returns the PNG path.
    """
    cells = read_vtu(vtu_path)
    scene = _scene(cells, z_exag)
    exag = scene.exag
    lo_x, hi_x = padded_limits(scene.cell_points, 0.02, exag)
    fig = new_figure()
    elev, azim = OBLIQUE
    ax3 = axes3d(fig, [-0.015, 0.09, 0.53, 0.78], lo_x, hi_x, exag, elev, azim)
    ax2 = axes2d(fig, [0.62, 0.17, 0.36, 0.68], lo_x, hi_x, 0, 1, 1.0, pad=0.03)
    _draw_view(ax3, scene, None)
    ax3.set_title("oblique view", fontsize=9, pad=0)
    _draw_view(ax2, scene, np.array([0.0, 0.0, 1.0]))
    ax2.set_title("top view (seen from +z)", fontsize=9, pad=4)
    fig.legend(handles=_legend_handles(scene.families), loc="lower center", bbox_to_anchor=(0.5, 0.0),
               ncol=len(scene.families) + 2, fontsize=7, frameon=False)
    lab = run_labels(vtu_path, run)
    variant = f", {lab['variant']} variant" if lab["variant"] else ""
    head = title if title is not None else (f"{lab['model'] or Path(vtu_path).stem} model: cell, nucleus and "
                                            f"cytoskeleton (undeformed){variant}")
    note = exaggeration_note(exag)
    fig.suptitle(head + (f"\n{note} in the oblique view" if note and "exaggerat" not in head else ""),
                 fontsize=10, y=0.985)
    return save_png(fig, out_png)


@dataclass(frozen=True)
class _Scene:
    """What the overview draws, at the reference positions x (um)."""

    x: np.ndarray
    cell_points: np.ndarray
    exag: float
    skin: np.ndarray  # (t, 3) the cell surface, outward
    nucleus_tris: np.ndarray  # (t, 3) the nucleus surface, outward
    nucleus_centre: np.ndarray
    families: list  # [(family, conn (m, 2))] of the families present, in FAMILIES order

    @property
    def scale(self) -> np.ndarray:
        return np.array([1.0, 1.0, self.exag])


def _scene(cells, z_exag) -> _Scene:
    x = cells.x0
    pts = cell_points(cells)
    exag = z_exaggeration(pts) if z_exag is None else float(z_exag)
    nuc, _f = cells.tets(REGION_IDS["nucleus"])
    nuc_tris = surface_triangles(nuc, x)[0] if len(nuc) else np.zeros((0, 3), np.int64)
    nuc_centre = x[np.unique(nuc)].mean(axis=0) if len(nuc) else pts.mean(axis=0)
    _t, lines, lfields = cells.cells([REGION_IDS[f] for f in FAMILIES], ("line",))
    lregion = lfields["region"]
    families = [(name, lines[lregion == REGION_IDS[name]]) for name in FAMILIES
                if np.any(lregion == REGION_IDS[name])]
    return _Scene(x, pts, exag, _cell_surface(cells, pts), nuc_tris, nuc_centre, families)


def _cell_surface(cells, pts) -> np.ndarray:
    """The membrane's triangles, outward; without a membrane block, the boundary of all tetrahedra."""
    x = cells.x0
    _t, mem, _f = cells.cells(REGION_IDS["membrane"], ("triangle", "triangle6"))
    if not len(mem):
        return surface_triangles(cells.tets([REGION_IDS["cytoplasm"], REGION_IDS["nucleus"]])[0], x)[0]
    skin = membrane_triangles(mem)
    # orient outward: away from the cell's centre of mass (cells are star-shaped about it)
    c = pts.mean(axis=0)
    n = np.cross(x[skin[:, 1]] - x[skin[:, 0]], x[skin[:, 2]] - x[skin[:, 0]])
    flip = np.einsum("ij,ij->i", n, x[skin].mean(axis=1) - c) < 0
    skin[flip] = skin[flip][:, [0, 2, 1]]
    return skin


def _draw_view(ax, scene: _Scene, toward) -> None:
    """One view (toward None: the oblique 3D view; else the 2D view from `toward`): the far side
    of the cell surface, the lines behind the nucleus, the nucleus, the lines in front of it,
    the near side of the cell surface."""
    elev, azim = OBLIQUE
    x = scene.x
    view = view_vector(elev, azim) if toward is None else toward
    skin_rgba = np.tile(SKIN_RGBA, (len(scene.skin), 1))

    def draw(verts, rgba, zorder, alpha, **kw):
        if toward is None:
            return draw_surface_3d(ax, verts, rgba, scene.scale, elev, azim, zorder, alpha, **kw)
        return draw_surface_2d(ax, verts, rgba, scene.scale, 0, 1, toward, zorder, alpha, **kw)

    # far side of the cell surface (seen from inside: flip the triangles)
    draw(x[scene.skin[:, [0, 2, 1]]], skin_rgba, 1, 0.10, edge=(0.4, 0.45, 0.5, 0.15), lw=0.3)
    fronts = []
    for name, conn in scene.families:
        mid = x[conn].mean(axis=1) * scene.scale
        behind = (mid - scene.nucleus_centre * scene.scale) @ view < 0
        fronts.append((name, conn[~behind]))
        _add_lines(ax, x, conn[behind], name, toward is None, zorder=2)
    if len(scene.nucleus_tris):
        nuc_rgba = np.tile(np.r_[np.array([int(NUCLEUS_COLOUR[i:i + 2], 16) for i in (1, 3, 5)]) / 255, 1.0],
                           (len(scene.nucleus_tris), 1))
        draw(x[scene.nucleus_tris], nuc_rgba, 3, 1.0)
    for name, conn in fronts:
        _add_lines(ax, x, conn, name, toward is None, zorder=4)
    draw(x[scene.skin], skin_rgba, 5, 0.12, edge=(0.35, 0.4, 0.45, 0.25), lw=0.3)


def _add_lines(ax, x, conn, family: str, in_3d: bool, zorder: int) -> None:
    from matplotlib.collections import LineCollection
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    if not len(conn):
        return
    if in_3d:
        ax.add_collection3d(Line3DCollection(x[conn], colors=FAMILY_COLOURS[family], linewidths=LINE_WIDTHS[family],
                                             zorder=zorder), autolim=False)
    else:
        ax.add_collection(LineCollection(x[conn][:, :, :2], colors=FAMILY_COLOURS[family],
                                         linewidths=LINE_WIDTHS[family], zorder=zorder))


def _legend_handles(families) -> list:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], color=FAMILY_COLOURS[n], lw=LINE_WIDTHS[n] + 0.6, label=f"{n} ({len(c)} elements)")
               for n, c in families]
    return handles + [Patch(facecolor=NUCLEUS_COLOUR, edgecolor="none", label="nucleus"),
                      Patch(facecolor=(0.55, 0.6, 0.68, 0.25), edgecolor=(0.35, 0.4, 0.45, 0.6),
                            label="cell surface")]
