"""Picture of a cytoskeleton topology: top, front and side views (matplotlib, Agg backend).

Lengths in um.  The flat and dome cells are 0.5 um thick and 25 um wide, so their front and
side views are drawn with the vertical axis exaggerated (the factor is in the axis label).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from endopipe.atomic import write_figure

COLOURS = {"MT": "tab:green", "AF": "tab:red", "AB": "tab:red", "IF": "tab:blue"}
# (title, horizontal axis, vertical axis) of the three orthographic views
VIEWS = (("top view", 0, 1), ("front view", 0, 2), ("side view", 1, 2))


def _cell_outline(geo, h: int, v: int) -> np.ndarray:
    """Outline (n, 2) of the cell projected on axes (h, v)."""
    t = np.linspace(0.0, 2.0 * np.pi, 361)
    if geo.model == "suspended":
        r = geo.params["radius_um"]
        return np.column_stack([r * np.cos(t), r * np.sin(t)])
    if geo.model == "adherent":
        a = geo.params["base_radius_um"]
        if v != 2:
            return np.column_stack([a * np.cos(t), a * np.sin(t)])
        big_r, zc = geo.params["sphere_radius_um"], geo.params["sphere_center_z_um"]
        s = np.linspace(-a, a, 201)
        return np.column_stack([np.r_[s, -a], np.r_[zc + np.sqrt(big_r**2 - s**2), 0.0]])
    edge = geo.params["edge_um"]
    if v != 2:
        ang = np.deg2rad(60.0 * np.arange(7))
        return edge * np.column_stack([np.cos(ang), np.sin(ang)])
    half = edge if h == 0 else edge * np.sqrt(3.0) / 2.0
    s = np.linspace(-half, half, 401)
    top = geo.top_height_um(np.abs(s))
    return np.column_stack([np.r_[s, half, -half, -half], np.r_[top, 0.0, 0.0, top[0]]])


def _nucleus_outline(geo, h: int, v: int) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, 361)
    c = np.asarray(geo.nucleus.center_um)
    semi = geo.nucleus.semi_axes_um
    return np.column_stack([c[h] + semi[h] * np.cos(t), c[v] + semi[v] * np.sin(t)])


def plot_topology(topo, geo, out_png) -> None:
    """Write a PNG with the three views of `topo` (a `Topology`) inside the cell `geo`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    x = topo.coordinates_um
    kinds = np.asarray(topo.kind)
    thin = geo.model in ("flat", "dome")
    exaggeration = 15.0 if thin else 1.0
    families = [("MT", topo.mt_elements), (topo.actin_family, topo.actin_elements), ("IF", topo.if_elements)]
    counts = topo.counts

    if thin:  # top view on the left, the two flat views stacked on the right
        fig = plt.figure(figsize=(15, 7.6), layout="constrained")
        grid = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.6])
        axes = [fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])]
    else:
        fig, axes = plt.subplots(1, 3, figsize=(15, 6.2), layout="constrained")
    for ax, (title, h, v) in zip(axes, VIEWS):
        cell = _cell_outline(geo, h, v)
        ax.plot(cell[:, 0], cell[:, 1], color="0.4", lw=1.0)
        nuc = _nucleus_outline(geo, h, v)
        ax.fill(nuc[:, 0], nuc[:, 1], color="tab:purple", alpha=0.15, lw=0)
        ax.plot(nuc[:, 0], nuc[:, 1], color="tab:purple", lw=1.0)
        for name, elems in families:
            if len(elems):
                segs = x[np.asarray(elems)][:, :, [h, v]]
                lw = {"MT": 1.6, "IF": 0.8}.get(name, 1.0)
                ax.add_collection(LineCollection(segs, colors=COLOURS[name], linewidths=lw, alpha=0.85))
        for kind, style in (("fa", dict(c="k", s=28, marker="o")),
                            ("nucleus_anchor", dict(c="tab:blue", s=10, marker="o")),
                            ("mt_inner", dict(c="tab:green", s=5, marker=".")),
                            ("centrosome", dict(c="tab:orange", s=120, marker="*", edgecolors="k", linewidths=0.5))):
            sel = kinds == kind
            ax.scatter(x[sel, h], x[sel, v], zorder=3, **style)
        names = "xyz"
        ax.set_xlabel(f"{names[h]} (um)")
        ax.set_ylabel(f"{names[v]} (um)" + (f", exaggerated x{exaggeration:g}" if v == 2 and thin else ""))
        ax.set_aspect(exaggeration if v == 2 else 1.0)
        ax.set_title(title)
        ax.margins(0.05)
    actin = topo.actin_family
    handles = [
        Line2D([], [], color=COLOURS["MT"], lw=1.6, label=f"MT: {counts['MT']} ({counts['MT_elements']} beam elements)"),
        Line2D([], [], color=COLOURS[actin], lw=1.0, label=f"{actin}: {counts[actin]}"),
        Line2D([], [], color=COLOURS["IF"], lw=0.8, label=f"IF: {counts['IF']}"),
        Line2D([], [], color="k", marker="o", ls="", label=f"FA: {counts['FA']}"),
        Line2D([], [], color="tab:orange", marker="*", ms=11, ls="", markeredgecolor="k", label="centrosome"),
        Line2D([], [], color="tab:blue", marker="o", ms=4, ls="", label="IF anchors on the nucleus"),
        Line2D([], [], color="tab:purple", lw=1.0, label="nucleus"),
        Line2D([], [], color="0.4", lw=1.0, label="cell"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, frameon=False)
    fig.suptitle(f"{topo.model} model: cytoskeleton (um)")
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    write_figure(fig, out_png, dpi=110)
    plt.close(fig)
