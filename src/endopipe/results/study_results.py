"""One study's points side by side: results/studies/{study}/study_summary.csv, changes.csv, plot.png.

`study_summary.csv`: every point's summary.csv rows with the columns study, point,
swept_key, swept_value in front (a `points` study: swept_key "point", swept_value the point's
name, then point_overrides, the point's own settings as "key=value; ...").  `changes.csv`: for
each run and quantity, the change from each point to the next (in config order),
(value_to - value_from) / |value_from|; for a sweep of mesh.size_factor from h to h/2 this is
the mesh-convergence figure of paper Section 2.5.  `plot.png`: each plotted quantity against
the swept value (a `points` study: against the point names), one line per run, each run in one
colour in every panel, named in the figure's one legend.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from endopipe.atomic import write_csv, write_figure
from endopipe.config.studies import expand_studies, sensitivity_design

STANDARD_QUANTITIES = ("reaction_force_at_max", "nucleus_max_eps1", "nucleus_min_eps3", "secant_modulus",
                       "shear_force_pN", "cytoplasm_max_shear_strain", "force_ratio_to_hybrid",
                       "prestress_cell_height_change_um")


def study_table(cfg: dict, study: str, point_summaries) -> pd.DataFrame:
    points = [p for p in expand_studies(cfg) if p.study == study]
    if not points:
        raise ValueError(f"studies.{study}: no such enabled study in the config")
    by_root = {str(Path(s).parent): s for s in point_summaries}
    spec = cfg["studies"][study]
    named = spec.get("points") or {}
    if spec.get("sensitivity"):  # a sample's own settings are its sampled values
        named = {point: own for point, _, own in sensitivity_design(cfg, spec)}
    key = "point" if named else (spec.get("sweep") or {}).get("key", "")
    frames = []
    for p in points:
        if p.root not in by_root:
            raise ValueError(f"studies.{study}: no summary.csv given for point {p.name} ({p.root})")
        df = pd.read_csv(by_root[p.root])
        # a point whose tree is shared (the main one, or another study's) takes only its own runs
        ran = pd.Series(list(zip(df["model"], df["case"], df["variant"])), index=df.index).isin(set(p.runs))
        df = df[ran].reset_index(drop=True)
        if named:
            df.insert(0, "point_overrides", point_overrides_text(named[p.name]))
        df.insert(0, "swept_value", p.value if p.value is not None else "")
        df.insert(0, "swept_key", key)
        df.insert(0, "point", p.name)
        df.insert(0, "study", study)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def point_overrides_text(overrides) -> str:
    """A point's own settings as 'key=value; key=value' ('' for none)."""
    return "; ".join(f"{k}={v}" for k, v in (overrides or {}).items())


def point_changes(table: pd.DataFrame) -> pd.DataFrame:
    """Change of every quantity of every run from each point to the next, in sweep order."""
    rows = []
    points = list(dict.fromkeys(table["point"]))
    values = dict(zip(table["point"], table["swept_value"]))
    for a, b in zip(points, points[1:]):
        left = table[table.point == a].set_index(["model", "case", "variant", "quantity"])
        right = table[table.point == b].set_index(["model", "case", "variant", "quantity"])
        for idx in left.index.intersection(right.index):
            va, vb = float(left.at[idx, "value"]), float(right.at[idx, "value"])
            rel = (vb - va) / abs(va) if va != 0 and np.isfinite(va) else math.nan
            rows.append({"model": idx[0], "case": idx[1], "variant": idx[2], "quantity": idx[3],
                         "unit": left.at[idx, "unit"], "from_point": a, "to_point": b,
                         "from_swept_value": values[a], "to_swept_value": values[b],
                         "value_from": va, "value_to": vb, "relative_change": rel})
    return pd.DataFrame(rows, columns=["model", "case", "variant", "quantity", "unit", "from_point", "to_point",
                                       "from_swept_value", "to_swept_value", "value_from", "value_to",
                                       "relative_change"])


def run_styles(runs) -> dict:
    """(model, case, variant) -> (colour, marker), one style per run for every panel of a figure,
    so the figure's one legend holds in each panel (a tension-only panel draws the tension run in
    the tension run's colour, not in the first colour of the cycle)."""
    runs = sorted(set(runs))
    palette = [f"C{k}" for k in range(10)]
    return {run: (palette[k % 10], "osd^v<>"[(k // 10) % 7]) for k, run in enumerate(runs)}


def plot_study(cfg: dict, study: str, table: pd.DataFrame, out_png) -> None:
    write_figure(study_figure(cfg, study, table), out_png)


def study_figure(cfg: dict, study: str, table: pd.DataFrame):
    """The study's plot: one panel per quantity against the swept value, one line per run, one
    legend for the figure (matplotlib Figure)."""
    from matplotlib.figure import Figure

    spec = cfg["studies"][study]
    outputs = (spec.get("sensitivity") or {}).get("outputs") or {}
    wanted = list(spec.get("quantities") or dict.fromkeys(o["quantity"] for o in outputs.values())
                  or STANDARD_QUANTITIES)
    present = [q for q in wanted if q in set(table["quantity"])]
    if set(table["variant"]) == {"hybrid"}:  # the ratio of a hybrid run to itself is 1: nothing to show
        present = [q for q in present if q != "force_ratio_to_hybrid"]
    n = max(len(present), 1)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(4.2 * cols, 3.2 * rows), dpi=100, layout="constrained")
    points = list(dict.fromkeys(table["point"]))
    swept = [table[table.point == p]["swept_value"].iloc[0] for p in points]
    numeric = all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in swept)
    x = [float(v) for v in swept] if numeric else list(range(len(points)))
    key = (spec.get("sweep") or {}).get("key", "") or "point"
    drawn = table[table.quantity.isin(present)]
    styles = run_styles(zip(drawn["model"], drawn["case"], drawn["variant"]))
    failed = _failed_points(table, points)
    n_runs = max(len(styles), 1)
    for i, q in enumerate(present):
        ax = fig.add_subplot(rows, cols, i + 1)
        sub = table[table.quantity == q]
        largest = 0.0
        for k, ((m, c, v), grp) in enumerate(sub.groupby(["model", "case", "variant"], sort=True)):
            ys = np.array([grp[grp.point == p]["value"].astype(float).iloc[0] if (grp.point == p).any() else np.nan
                           for p in points])
            colour, marker = styles[(m, c, v)]
            if numeric:
                ax.plot(x, ys, "-", marker=marker, color=colour, label=f"{m}/{c}/{v}")
            else:  # categorical: points side by side, no line between readings
                shift = 0.12 * (k - (n_runs - 1) / 2) if n_runs > 1 else 0.0
                ax.plot([xi + shift for xi in x], ys, linestyle="none", marker=marker, ms=6, color=colour,
                        label=f"{m}/{c}/{v}")
            finite = ys[np.isfinite(ys)]
            if finite.size > 1 and finite[0] != 0:
                largest = max(largest, float(np.abs(finite / finite[0] - 1.0).max()))
        for xi, p in zip(x, points):  # a point where a run of this panel failed: a red cross at the bottom
            if any(failed.get((p, run)) for run in {tuple(r) for r in sub[["model", "case", "variant"]].values}):
                ax.plot(xi, 0.02, "x", color="#d62728", ms=9, mew=2, transform=ax.get_xaxis_transform(), clip_on=False)
        _keep_small_changes_small(ax, sub["value"].astype(float))
        unit = str(sub["unit"].iloc[0])
        ax.set_title(f"{q}" + ("" if unit in ("1", "") else f" ({unit})")
                     + f"\nlargest change from the first point {largest:.1%}", fontsize=8)
        ax.set_xlabel(key, fontsize=8)
        if not numeric:  # categorical: one tick per point, tilted when the names are long
            long = max(len(str(p)) for p in points) > 10
            ax.set_xticks(x, [str(p) for p in points], fontsize=7, rotation=25 if long else 0,
                          ha="right" if long else "center")
        ax.grid(alpha=0.3)
    if any(failed.values()):
        fig.text(0.01, 0.01, "red x: a run failed at this point (no value)", fontsize=7, color="#d62728")
    if styles:
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=c, marker=mk, label="/".join(run)) for run, (c, mk) in styles.items()]
        fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4), fontsize=7)
    if not present:
        fig.add_subplot(1, 1, 1).text(0.5, 0.5, "no plotted quantity was computed", ha="center")
    fig.suptitle(f"study {study}: {spec.get('description', '')}", fontsize=10)
    return fig


def _failed_points(table: pd.DataFrame, points) -> dict:
    """{(point, (model, case, variant)): True} where the run did not converge at that point."""
    conv = table[table.quantity == "converged"]
    return {(r.point, (r.model, r.case, r.variant)): float(r.value) != 1.0 for r in conv.itertuples()}


def _keep_small_changes_small(ax, values: pd.Series, floor: float = 0.1) -> None:
    """Widen the y range to at least `floor` x the largest |value| around the values, so that a
    change of 2% does not fill the panel."""
    finite = values[np.isfinite(values)]
    if finite.empty:
        return
    lo, hi = float(finite.min()), float(finite.max())
    need = floor * max(abs(lo), abs(hi))
    if hi - lo < need:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - 0.5 * need, mid + 0.5 * need)


def collect_study(cfg: dict, study: str, point_summaries, out_csv, out_changes_csv, out_png) -> pd.DataFrame:
    table = study_table(cfg, study, point_summaries)
    write_csv(Path(out_csv), table)
    write_csv(Path(out_changes_csv), point_changes(table))
    plot_study(cfg, study, table, out_png)
    return table
