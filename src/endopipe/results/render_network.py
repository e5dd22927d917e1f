"""The prestressed cytoskeleton beside the undeformed one (PNG, matplotlib, Agg).

Reads a state VTU written by `endopipe.job.vtu.write_state_vtu` with `endopipe.results.render.read_vtu`: the
cells of the ``line`` blocks whose region is AF, AB, IF or MT (`render.REGIONS`), point data
``displacement_um`` and cell data ``force_pN`` (truss force; MT axial force, pN).  Left: the
lines at their reference positions x0, coloured by family; right: at x0 + displacement_um,
coloured by force_pN on a diverging colour map centred at 0 (compression blue, tension red),
with a colour bar in pN.  The nucleus surface, where the file has one, is drawn faint grey in
both panels.  Both panels share their axis limits, so the displacement shows.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from endopipe.results import render

FAMILIES = ("AF", "AB", "IF", "MT")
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


def network_lines(cells: render.VtuCells) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(conn (m, 2) node ids, region (m,), force_pN (m,)) of the AF/AB/IF/MT line cells of a state.

    ValueError if there is no such line or the lines have no cell field force_pN.
    """
    _t, lines, fields = cells.cells([render.REGIONS[f] for f in FAMILIES], ("line",))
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
    from matplotlib import colormaps
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    cells = render.read_vtu(vtu_path)
    ids = [render.REGIONS[f] for f in FAMILIES]
    lines, region, force_pN = network_lines(cells)
    x0, x1 = cells.positions(deformed=False), cells.positions(deformed=True)
    used = np.unique(lines)
    pts = np.vstack([render._cell_points(cells), x0[used], x1[used]])
    exag = render.z_exaggeration(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.02 * (hi - lo).max()
    lo, hi = lo - pad, hi + pad
    nuc, _f = cells.tets(render.REGIONS["nucleus"])
    nuc_tris = render.surface_triangles(nuc, x0)[0] if len(nuc) else np.zeros((0, 3), np.int64)
    elev, azim = render.OBLIQUE
    scale = np.array([1.0, 1.0, exag])
    grey = np.tile([0.6, 0.6, 0.6, 1.0], (len(nuc_tris), 1))

    fig = render._new_figure(FIGSIZE_IN)
    left = render._axes3d(fig, [0.0, 0.08, 0.44, 0.76], lo, hi, exag, elev, azim)
    right = render._axes3d(fig, [0.45, 0.08, 0.41, 0.76], lo, hi, exag, elev, azim)
    for ax, x in ((left, x0), (right, x1)):
        if len(nuc_tris):
            render._draw_surface_3d(ax, x[nuc_tris], grey, scale, elev, azim, zorder=1, alpha=0.12)
    present = [f for f in FAMILIES if np.any(region == render.REGIONS[f])]
    for fam in present:
        sel = region == render.REGIONS[fam]
        left.add_collection3d(Line3DCollection(x0[lines[sel]], colors=render.FAMILY_COLOURS[fam],
                                               linewidths=LINE_WIDTHS[fam], zorder=2), autolim=False)
    norm = _force_norm(force_pN)
    cmap = colormaps[FORCE_CMAP]
    colours = render._field_colours(force_pN, norm, cmap)
    widths = np.array([LINE_WIDTHS[f] for f in FAMILIES])[np.searchsorted(ids, region)]
    # a grey underlay, so a line at (near) zero force, white in the colour map, still shows
    right.add_collection3d(Line3DCollection(x1[lines], colors=[UNDERLAY], linewidths=widths + 0.5, zorder=2),
                           autolim=False)
    right.add_collection3d(Line3DCollection(x1[lines], colors=colours, linewidths=widths, zorder=3), autolim=False)
    u_max = float(np.linalg.norm(x1[used] - x0[used], axis=1).max())
    left.set_title("undeformed (x0), by family", fontsize=9)
    right.set_title(f"prestressed (x0 + displacement_um, max |u| {u_max:.3g} um), by axial force", fontsize=9)
    cb = render._colourbar(fig, right, norm, cmap, "axial force (pN): compression < 0 < tension")
    cb.set_ticks(sorted({norm.vmin, 0.5 * norm.vmin, 0.0, 0.5 * norm.vmax, norm.vmax}))
    cb.ax.yaxis.set_major_formatter(lambda v, _pos: f"{v:.3g}")
    handles = [Line2D([], [], color=render.FAMILY_COLOURS[f], lw=LINE_WIDTHS[f] + 0.6,
                      label=f"{f} ({int(np.sum(region == render.REGIONS[f]))} elements)") for f in present]
    fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.02, 0.0), ncol=len(handles), fontsize=7,
               frameon=False)
    finite = force_pN[np.isfinite(force_pN)]
    span = f"force {finite.min():.3g} to {finite.max():.3g} pN" if finite.size else "no finite force"
    head = title if title is not None else f"{render._title_head(vtu_path)}: the cytoskeleton, {span}"
    note = render._exaggeration_note(exag)
    fig.suptitle(head + (f" ({note})" if note else ""), fontsize=10, y=0.985)
    return render._save(fig, out_png)
