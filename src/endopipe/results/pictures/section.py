"""The section picture: the cytoplasm's shear strain on the vertical section through the cell
centre, with the nucleus section and the cell's deformed and undeformed outlines."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from endopipe.names import REGION_IDS
from endopipe.results.pictures.canvas import (CMAP, FIGSIZE_IN, axes2d, colour_limits, colour_norm, colourbar,
                                              colourbar_extend, field_colours, new_figure, range_text, save_png)
from endopipe.results.pictures.geometry import (exaggeration_note, linear_subtets, section_polygons,
                                                section_segments, surface_triangles, z_exaggeration)
from endopipe.results.pictures.state_vtu import (FIELD_DESCRIPTIONS, FIELD_UNITS, SHEAR_FIELD, cell_points, read_vtu,
                                                 title_head)

_AXES = {"x": 0, "y": 1, "z": 2}


def render_cytoplasm_shear(vtu_path, out_png, *, plane_axis="y", plane_position_um=None, field=SHEAR_FIELD,
                           title=None, deformed=True, clim=None, z_exag=None, show_reference=True,
                           show_nucleus_field=False, cmap=CMAP, run=None, title_note="") -> tuple[float, float]:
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

    if plane_axis not in ("x", "y"):
        raise ValueError(f"plane_axis must be 'x' or 'y' (a vertical section), got {plane_axis!r}")
    axis = _AXES[plane_axis]
    h = 1 - axis  # the horizontal axis seen: x for a y-section, y for an x-section
    cells = read_vtu(vtu_path)
    cyto_vals = cells.field(field, REGION_IDS["cytoplasm"])
    nuc_vals = cells.field(field, REGION_IDS["nucleus"])
    cyto, _f = cells.tets(REGION_IDS["cytoplasm"])
    nuc, _f = cells.tets(REGION_IDS["nucleus"])
    if not len(cyto):
        raise ValueError(f"{vtu_path}: no cytoplasm (region {REGION_IDS['cytoplasm']}) tetrahedra")
    ranged = np.concatenate([cyto_vals, nuc_vals]) if show_nucleus_field else cyto_vals
    lo, hi = colour_limits(ranged, clim, f"{vtu_path}: field {field!r} on the cytoplasm")
    norm, cm = colour_norm(lo, hi), colormaps[cmap]
    pts = cell_points(cells)
    exag = z_exaggeration(pts) if z_exag is None else float(z_exag)
    centre, cut_at = _plane_position(pts, axis, plane_position_um)
    plane = _Plane(axis, cut_at, cells.x0, cells.positions(deformed))

    outer = surface_triangles(np.concatenate([cyto, nuc]) if len(nuc) else cyto)[0]
    seg_def = section_segments(outer, plane.x_ref, plane.x_draw, axis, cut_at)
    seg_ref = section_segments(outer, plane.x_ref, plane.x_ref, axis, cut_at)
    both = np.concatenate([seg_def, seg_ref] if show_reference else [seg_def]).reshape(-1, 3)
    if not len(both):
        raise ValueError(f"{vtu_path}: the plane {plane_axis} = {centre:g} um does not cut the cell")
    fig, ax, height_in = _section_axes(both.min(axis=0), both.max(axis=0), h, exag)
    polys, vals = plane.cut(cyto, cyto_vals)
    ax.add_collection(_polygons(polys[:, :, [h, 2]], field_colours(vals, norm, cm), zorder=1))
    handles = []
    if len(nuc):
        nucleus_face = None if show_nucleus_field else "0.82"
        handles.append(_draw_nucleus(ax, plane, nuc, nuc_vals, h, nucleus_face, norm, cm))
    handles += _draw_outlines(ax, seg_def[:, :, [h, 2]], seg_ref[:, :, [h, 2]], deformed, show_reference)
    ax.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=len(handles), fontsize=7,
              frameon=False, borderaxespad=0.2, handlelength=1.8)
    what = "cytoplasm and nucleus" if show_nucleus_field else "cytoplasm"
    colourbar(fig, ax, norm, cm, f"{field} ({FIELD_UNITS.get(field, '-')})",
              extend=colourbar_extend(ranged, lo, hi))
    fig.text(0.99, 0.015, range_text(f"{what} elements", field, ranged, clim, lo, hi),
             ha="right", va="bottom", fontsize=7, color="0.3")
    state = "deformed" if deformed else "reference configuration"
    head = title if title is not None else (f"{title_head(vtu_path, run)} ({state}): {what} "
                                            f"{FIELD_DESCRIPTIONS.get(field, field)}, "
                                            f"section {plane_axis} = {centre:.2f} µm") + title_note
    note = exaggeration_note(exag)
    fig.suptitle(head + (f"\n{note}" if note and "exaggerat" not in head else ""), fontsize=10,
                 y=1.0 - 0.05 / height_in, va="top")
    save_png(fig, out_png)
    return lo, hi


@dataclass(frozen=True)
class _Plane:
    """The material plane x_ref[:, axis] = position, drawn at the points x_draw."""

    axis: int
    position: float
    x_ref: np.ndarray
    x_draw: np.ndarray

    def cut(self, tets, values) -> tuple[np.ndarray, np.ndarray]:
        """Cut polygons (as triangles) of the tetrahedra `tets` and the value of the element of each."""
        sub, src = linear_subtets(tets)
        polys, rows = section_polygons(sub, self.x_ref, self.x_draw, self.axis, self.position)
        return polys, values[src[rows]]


def _plane_position(pts, axis: int, plane_position_um) -> tuple[float, float]:
    """(the plane's position, um: the middle of the cell's extent unless given; where it cuts)."""
    centre = 0.5 * (pts[:, axis].min() + pts[:, axis].max()) if plane_position_um is None else float(plane_position_um)
    # a plane through mesh nodes would give degenerate cuts: nudge it by a negligible length
    span = float((pts.max(axis=0) - pts.min(axis=0)).max())
    return centre, centre + 1e-7 * span


def _section_axes(lo_x, hi_x, h: int, exag: float):
    """(figure, axes, figure height in inches) fitting the section lo_x..hi_x: 900 px wide, 260..420 px high
    (slabs are wide and low)."""
    width_in, top_in, bottom_in = FIGSIZE_IN[0] * 0.76, 0.85, 0.62
    span = np.maximum(hi_x - lo_x, 1e-9) * 1.06
    height_in = float(np.clip(width_in * span[2] * exag / span[h] + top_in + bottom_in, 2.6, FIGSIZE_IN[1]))
    fig = new_figure((FIGSIZE_IN[0], height_in))
    ax = axes2d(fig, [0.07, bottom_in / height_in, 0.76, 1.0 - (top_in + bottom_in) / height_in], lo_x, hi_x,
                h, 2, exag, pad=0.03)
    return fig, ax, height_in


def _polygons(polys_2d, facecolors, zorder: int):
    from matplotlib.collections import PolyCollection

    return PolyCollection(polys_2d, facecolors=facecolors, edgecolors="face", linewidths=0.3, zorder=zorder)


def _draw_nucleus(ax, plane: _Plane, nuc, nuc_vals, h: int, face, norm, cm):
    """The nucleus section, in `face` colour (None: coloured by its values), and its outline;
    returns its legend handle."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Patch

    npolys, nvals = plane.cut(nuc, nuc_vals)
    if len(npolys):
        ax.add_collection(_polygons(npolys[:, :, [h, 2]], field_colours(nvals, norm, cm) if face is None else face,
                                    zorder=2))
    nseg = section_segments(surface_triangles(nuc)[0], plane.x_ref, plane.x_draw, plane.axis, plane.position)
    ax.add_collection(LineCollection(nseg[:, :, [h, 2]], colors="0.15", linewidths=1.0, zorder=4))
    return Patch(facecolor="none" if face is None else face, edgecolor="0.15", label="nucleus")


def _draw_outlines(ax, seg_def_2d, seg_ref_2d, deformed: bool, show_reference: bool) -> list:
    """The cell's outline (black) and, for a deformed state, its undeformed outline (dashed);
    returns their legend handles."""
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    ax.add_collection(LineCollection(seg_def_2d, colors="k", linewidths=1.0, zorder=4))
    handles = [Line2D([], [], color="k", lw=1.0, label="cell (deformed)" if deformed else "cell")]
    if show_reference and deformed:
        ax.add_collection(LineCollection(seg_ref_2d, colors="0.35", linewidths=0.8, linestyles=(0, (3, 2)), zorder=3))
        handles.append(Line2D([], [], color="0.35", lw=0.8, ls=(0, (3, 2)), label="cell (undeformed)"))
    return handles
