"""The nucleus picture: the nucleus outer surface coloured by a principal logarithmic strain of
its elements, an oblique view and the view along y (x-z plane)."""
from __future__ import annotations

import numpy as np

from endopipe.names import REGION_IDS
from endopipe.results.pictures.canvas import (CMAP, OBLIQUE, axes2d, axes3d, colour_limits, colour_norm, colourbar,
                                              colourbar_extend, draw_surface_2d, draw_surface_3d, field_colours,
                                              new_figure, padded_limits, range_text, save_png)
from endopipe.results.pictures.geometry import exaggeration_note, surface_triangles, z_exaggeration
from endopipe.results.pictures.state_vtu import FIELD_DESCRIPTIONS, FIELD_UNITS, cell_points, read_vtu, title_head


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
    values = cells.field(field, REGION_IDS["nucleus"])
    conn, _f = cells.tets(REGION_IDS["nucleus"])
    if not len(conn):
        raise ValueError(f"{vtu_path}: no nucleus (region {REGION_IDS['nucleus']}) tetrahedra")
    lo, hi = colour_limits(values, clim, f"{vtu_path}: field {field!r} on the nucleus")
    norm, cm = colour_norm(lo, hi), colormaps[cmap]
    exag = z_exaggeration(cell_points(cells)) if z_exag is None else float(z_exag)
    scale = np.array([1.0, 1.0, exag])

    x = cells.positions(deformed)
    tris, owner = surface_triangles(conn, cells.x0)
    verts = x[tris]
    rgba = field_colours(values[owner], norm, cm)
    lo_x, hi_x = padded_limits(x[np.unique(conn)], 0.03, exag)

    fig = new_figure()
    elev, azim = OBLIQUE
    ax = axes3d(fig, [-0.015, 0.07, 0.50, 0.77], lo_x, hi_x, exag, elev, azim)
    draw_surface_3d(ax, verts, rgba, scale, elev, azim)
    ax.set_title("oblique view", fontsize=9, pad=0)
    ax2 = axes2d(fig, [0.575, 0.16, 0.295, 0.68], lo_x, hi_x, 0, 2, exag)
    draw_surface_2d(ax2, verts, rgba, scale, 0, 2, np.array([0.0, -1.0, 0.0]))
    ax2.set_title("side view along +y (x-z plane)", fontsize=9)
    colourbar(fig, ax2, norm, cm, f"{field} ({FIELD_UNITS.get(field, '-')})", extend=colourbar_extend(values, lo, hi))
    state = "deformed" if deformed else "reference configuration"
    head = title if title is not None else (f"{title_head(vtu_path, run)} ({state}): nucleus surface, "
                                            f"{FIELD_DESCRIPTIONS.get(field, field)}")
    note = exaggeration_note(exag)
    fig.suptitle(head + (f"\n{note}" if note and "exaggerat" not in head else ""), fontsize=10, y=0.985)
    fig.text(0.99, 0.015, range_text("nucleus elements", field, values, clim, lo, hi),
             ha="right", va="bottom", fontsize=7, color="0.3")
    save_png(fig, out_png)
    return lo, hi

