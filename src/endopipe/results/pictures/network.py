"""The network picture: the prestressed cytoskeleton beside the undeformed one.

Reads a state VTU (`state_vtu.read_vtu`): the cells of the ``line`` blocks whose region is AF,
AB, IF or MT (`endopipe.names.REGION_IDS`), point data ``displacement_um`` and cell data
``force_pN`` (truss force; MT axial force, pN).  Left: the lines at their reference positions
x0, coloured by family; right: at x0 + displacement_um, coloured by force_pN on a diverging
colour map centred at 0 (compression blue, tension red), with a colour bar in pN.  The nucleus
surface, where the file has one, is drawn faint grey in both panels.  Both panels share their
axis limits, so the displacement shows.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from endopipe.names import FAMILIES, REGION_IDS
from endopipe.results.pictures.canvas import (FAMILY_COLOURS, OBLIQUE, axes3d, colourbar, draw_surface_3d,
                                              field_colours, new_figure, save_png)
from endopipe.results.pictures.geometry import exaggeration_note, surface_triangles, z_exaggeration
from endopipe.results.pictures.state_vtu import VtuCells, cell_points, read_vtu, title_head

FORCE_CMAP = "RdBu_r"  # blue below 0 (compression), red above (tension)
LINE_WIDTHS = {"AF": 0.9, "AB": 1.6, "IF": 0.8, "MT": 1.4}
FIGSIZE_IN = (10.0, 4.8)
UNDERLAY = (0.55, 0.55, 0.55, 1.0)


def _force_norm(force_pN):
    """A diverging norm with 0 at the colour map's centre; each side spans its own extreme."""
    from matplotlib.colors import TwoSlopeNorm

    finite = force_pN[np.isfinite(force_pN)]
    scale = max(float(np.abs(finite).max()) if finite.size else 0.0, 1e-9)
    lo = min(float(finite.min()) if finite.size else 0.0, -1e-6 * scale)
    hi = max(float(finite.max()) if finite.size else 0.0, 1e-6 * scale)
    return TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)


def network_lines(cells: VtuCells) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(conn (m, 2) node ids, region (m,), force_pN (m,)) of the AF/AB/IF/MT line cells of a state.

    ValueError if there is no such line or the lines have no cell field force_pN.
    """
    _t, lines, fields = cells.cells([REGION_IDS[f] for f in FAMILIES], ("line",))
    if not len(lines):
        raise ValueError(f"{cells.path}: no line cells of the regions {FAMILIES} (no cytoskeleton to draw)")
    if "force_pN" not in fields:
        raise ValueError(f"{cells.path}: the line cells have no cell field 'force_pN'")
    return lines, fields["region"], np.asarray(fields["force_pN"], float)


def render_prestressed_network(vtu_path, out_png, *, title=None) -> Path:
    """Two 3D panels of the cytoskeleton lines of `vtu_path`: undeformed by family, and
    prestressed (x0 + displacement_um) coloured by force_pN (pN).  Returns the PNG path.

    ValueError as `network_lines`.
    """
    cells = read_vtu(vtu_path)
    lines, region, force_pN = network_lines(cells)
    x0, x1 = cells.positions(deformed=False), cells.positions(deformed=True)
    used = np.unique(lines)
    pts = np.vstack([cell_points(cells), x0[used], x1[used]])
    exag = z_exaggeration(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.02 * (hi - lo).max()
    lo, hi = lo - pad, hi + pad
    nuc, _f = cells.tets(REGION_IDS["nucleus"])
    nuc_tris = surface_triangles(nuc, x0)[0] if len(nuc) else np.zeros((0, 3), np.int64)
    elev, azim = OBLIQUE
    scale = np.array([1.0, 1.0, exag])
    grey = np.tile([0.6, 0.6, 0.6, 1.0], (len(nuc_tris), 1))

    fig = new_figure(FIGSIZE_IN)
    left = axes3d(fig, [0.0, 0.08, 0.44, 0.76], lo, hi, exag, elev, azim)
    right = axes3d(fig, [0.45, 0.08, 0.41, 0.76], lo, hi, exag, elev, azim)
    for ax, x in ((left, x0), (right, x1)):
        if len(nuc_tris):
            draw_surface_3d(ax, x[nuc_tris], grey, scale, elev, azim, zorder=1, alpha=0.12)
    present = [f for f in FAMILIES if np.any(region == REGION_IDS[f])]
    _draw_by_family(left, x0, lines, region, present)
    _draw_by_force(fig, right, x1, lines, region, force_pN)
    u_max = float(np.linalg.norm(x1[used] - x0[used], axis=1).max())
    left.set_title("undeformed (x0), by family", fontsize=9)
    right.set_title(f"prestressed (x0 + displacement_um, max |u| {u_max:.3g} um), by axial force", fontsize=9)
    fig.legend(handles=_family_handles(region, present), loc="lower left", bbox_to_anchor=(0.02, 0.0),
               ncol=len(present), fontsize=7, frameon=False)
    finite = force_pN[np.isfinite(force_pN)]
    span = f"force {finite.min():.3g} to {finite.max():.3g} pN" if finite.size else "no finite force"
    head = title if title is not None else f"{title_head(vtu_path)}: the cytoskeleton, {span}"
    note = exaggeration_note(exag)
    fig.suptitle(head + (f" ({note})" if note else ""), fontsize=10, y=0.985)
    return save_png(fig, out_png)


def _draw_by_family(ax, x0, lines, region, present) -> None:
    """The lines at their reference positions, in their family's colour."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    for fam in present:
        sel = region == REGION_IDS[fam]
        ax.add_collection3d(Line3DCollection(x0[lines[sel]], colors=FAMILY_COLOURS[fam],
                                             linewidths=LINE_WIDTHS[fam], zorder=2), autolim=False)


def _draw_by_force(fig, ax, x1, lines, region, force_pN) -> None:
    """The lines at their prestressed positions, coloured by force_pN, and the colour bar (pN)."""
    from matplotlib import colormaps
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    norm = _force_norm(force_pN)
    cmap = colormaps[FORCE_CMAP]
    colours = field_colours(force_pN, norm, cmap)
    ids = [REGION_IDS[f] for f in FAMILIES]
    widths = np.array([LINE_WIDTHS[f] for f in FAMILIES])[np.searchsorted(ids, region)]
    # a grey underlay, so a line at (near) zero force, white in the colour map, still shows
    ax.add_collection3d(Line3DCollection(x1[lines], colors=[UNDERLAY], linewidths=widths + 0.5, zorder=2),
                        autolim=False)
    ax.add_collection3d(Line3DCollection(x1[lines], colors=colours, linewidths=widths, zorder=3), autolim=False)
    cb = colourbar(fig, ax, norm, cmap, "axial force (pN): compression < 0 < tension")
    cb.set_ticks(sorted({norm.vmin, 0.5 * norm.vmin, 0.0, 0.5 * norm.vmax, norm.vmax}))
    cb.ax.yaxis.set_major_formatter(lambda v, _pos: f"{v:.3g}")


def _family_handles(region, present) -> list:
    from matplotlib.lines import Line2D

    return [Line2D([], [], color=FAMILY_COLOURS[f], lw=LINE_WIDTHS[f] + 0.6,
                   label=f"{f} ({int(np.sum(region == REGION_IDS[f]))} elements)") for f in present]
