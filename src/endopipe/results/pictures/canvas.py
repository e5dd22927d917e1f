"""Figures, axes, colours and shading shared by every picture, and the saving of a PNG.

Figures are `matplotlib.figure.Figure` on an Agg canvas (no pyplot state).  Surfaces are drawn
as painter-ordered triangles facing the viewer, shaded by a light above-left of the viewer.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from endopipe.atomic import write_figure

FAMILY_COLOURS = {"AF": "tab:red", "AB": "tab:orange", "IF": "tab:green", "MT": "tab:blue"}
CMAP = "viridis"
NAN_COLOUR = (0.75, 0.75, 0.75, 1.0)
FIGSIZE_IN = (9.0, 4.2)  # 900 x 420 px at DPI
DPI = 100
OBLIQUE = (22.0, -58.0)  # elevation, azimuth (degrees) of the oblique views


def new_figure(size_in=FIGSIZE_IN):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig, out_png) -> Path:
    """Write `fig` to `out_png` (its folder made if needed; no software stamp) and clear it."""
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_figure(fig, out, dpi=DPI, metadata={"Software": None})
    fig.clear()
    return out


def padded_limits(points, pad_fraction: float, exag: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Axis limits (lo, hi) around `points`, padded by pad_fraction of their largest extent (the
    vertical pad divided by the exaggeration `exag`, so it looks as wide as the others)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = pad_fraction * (hi - lo).max()
    return lo - pad * np.array([1, 1, 1 / exag]), hi + pad * np.array([1, 1, 1 / exag])


def view_vector(elev: float, azim: float) -> np.ndarray:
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


def axes3d(fig, rect, lo, hi, exag, elev, azim):
    """Orthographic 3D axes spanning lo..hi (um), z drawn `exag` times taller."""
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


def axes2d(fig, rect, lo, hi, h, v, exag, pad=0.04):
    """2D axes of coordinates h (horizontal) and v (vertical), z drawn `exag` times taller."""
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


def colourbar(fig, ax, norm, cmap, label, extend="neither"):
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


def colourbar_extend(values, lo, hi) -> str:
    """Colour-bar arrows for values outside fixed colour limits."""
    finite = values[np.isfinite(values)]
    below, above = bool((finite < lo).any()), bool((finite > hi).any())
    return {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}[(below, above)]


def field_colours(values, norm, cmap) -> np.ndarray:
    """RGBA (n, 4) of `values` in `cmap` under `norm`; NAN_COLOUR where a value is not finite."""
    rgba = np.asarray(cmap(norm(np.where(np.isfinite(values), values, norm.vmin))), float)
    rgba[~np.isfinite(values)] = NAN_COLOUR
    return rgba


def draw_surface_3d(ax, verts, rgba, scale, elev, azim, zorder=1, alpha=1.0, edge=None, lw=0.25):
    """The triangles `verts` (t, 3, 3) that face the viewer, shaded, on 3D axes; returns their rows."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    view = view_vector(elev, azim)
    keep, normals = _visible(verts, scale, view)
    colours = _shade(rgba[keep], normals, view)
    colours[:, 3] = alpha
    coll = Poly3DCollection(verts[keep], facecolors=colours, edgecolors=colours if edge is None else edge,
                            linewidths=lw, zorder=zorder)
    ax.add_collection3d(coll, autolim=False)
    return keep


def draw_surface_2d(ax, verts, rgba, scale, h, v, toward_viewer, zorder=1, alpha=1.0, edge=None, lw=0.25):
    """Orthographic view along the remaining axis; toward_viewer: unit vector from the scene to the viewer."""
    from matplotlib.collections import PolyCollection

    keep, normals = _visible(verts, scale, toward_viewer)
    colours = _shade(rgba[keep], normals, toward_viewer)
    colours[:, 3] = alpha
    coll = PolyCollection(verts[keep][:, :, [h, v]], facecolors=colours,
                          edgecolors=colours if edge is None else edge, linewidths=lw, zorder=zorder)
    ax.add_collection(coll)
    return keep


def colour_limits(values, clim, what) -> tuple[float, float]:
    """`clim` checked, or the finite range of `values` (ValueError naming `what` if none)."""
    if clim is not None:
        lo, hi = float(clim[0]), float(clim[1])
        if not hi >= lo:
            raise ValueError(f"clim must be (low, high) with low <= high, got {clim!r}")
        return lo, hi
    finite = values[np.isfinite(values)]
    if not finite.size:
        raise ValueError(f"{what} has no finite values")
    return float(finite.min()), float(finite.max())


def range_text(what, field, values, clim, lo, hi) -> str:
    """The picture's footnote: the range of `field` over `what`, and the colour limits if fixed."""
    finite = values[np.isfinite(values)]
    text = f"{what}: {field} from {finite.min():.3g} to {finite.max():.3g}" if finite.size else f"{what}: no {field}"
    return text + ("" if clim is None else f"; colour limits fixed at {lo:.3g} … {hi:.3g}")


def colour_norm(lo, hi):
    """Linear colour scale lo..hi (a small symmetric range around a constant field)."""
    from matplotlib.colors import Normalize

    if hi <= lo:  # a constant field: a small symmetric range so the colour bar can be drawn
        w = max(abs(lo), 1.0) * 1e-6
        return Normalize(lo - w, hi + w)
    return Normalize(lo, hi)
