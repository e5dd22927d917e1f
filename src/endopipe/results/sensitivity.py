"""One sensitivity study analysed: its sample, its outputs and their indices (SALib).

From the study's study_summary.csv (every sample point's summary rows) this writes, beside it:

- `sensitivity_samples.csv`: one row per sample point: its unit coordinate u_<parameter>, the
  parameter's value (a `times` parameter: the factor; a `ratio_to` one: the ratio) and each
  output (empty where the run failed);
- `sensitivity_indices.csv`: per output and parameter, Morris's mu* (mean |elementary effect|,
  in the output's unit per unit range of the parameter; Campolongo et al. 2007), its bootstrap
  confidence interval, mu and sigma; or Sobol's S1 and ST with theirs (Saltelli et al. 2010);
  the parameter's rank for that output, and how many samples the analysis used;
- `sensitivity_ranges.csv`: per output, the range the sample reached, the paper's value where
  the output names a target, whether the range holds it, and the sample closest to it;
- `sensitivity.png`: per output, a bar chart of mu* (or S1 and ST) with the intervals.

A sample whose run failed has no output: Morris drops the steps with such a point at either end
(an elementary effect needs both), Sobol cannot drop points of its design and leaves that
output unanalysed; both say so in the tables.  Morris's statistics are computed here from the
steps (`morris_elementary_effects`), as SALib's `morris.analyze` computes them from complete
trajectories (a test checks they agree there); SALib's analysis would drop whole trajectories.  The analysis code (`analyse`) is the one the
tests feed the Ishigami function through.
"""
from __future__ import annotations

import math
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pandas as pd

from endopipe.atomic import write_csv, write_figure
from endopipe.config.sensitivity import parameter_keys, salib_problem, sensitivity_section, unit_to_value
from endopipe.config.studies import sensitivity_design
from endopipe.config.targets import paper_targets

INDEX_COLUMNS = ["study", "method", "output", "run", "quantity", "unit", "parameter", "keys", "mu_star",
                 "mu_star_conf", "mu", "sigma", "S1", "S1_conf", "ST", "ST_conf", "rank", "samples_used",
                 "samples_failed", "note"]
RANGE_COLUMNS = ["study", "output", "run", "quantity", "unit", "target", "paper_value", "min", "max",
                 "reaches_paper_value", "closest_sample", "closest_value", "closest_parameters", "samples_used"]
DOMINANT_SHARE = 0.5  # a dominant parameter: its index is at least this share of the largest one


def analyse(method: str, names, unit_x: np.ndarray, y: np.ndarray, *, resamples: int = 1000,
            confidence_level: float = 0.95, seed: int = 0) -> tuple[pd.DataFrame, int, str]:
    """(indices per parameter, samples used, note) of one output `y` over the unit sample `unit_x`
    (rows in SALib's sampling order).  Morris: columns mu_star, mu_star_conf, mu, sigma; Sobol:
    S1, S1_conf, ST, ST_conf.  Rows whose y is not finite are handled as the module says."""
    names = list(names)
    k = len(names)
    y = np.asarray(y, dtype=float)
    unit_x = np.asarray(unit_x, dtype=float)
    if method == "morris":
        effects, dropped, steps = morris_elementary_effects(unit_x, y, k)
        notes = [f"{dropped} of {steps} steps dropped (a failed run at one end)"] if dropped else []
        few = [n for n, e in zip(names, effects) if len(e) < 2]
        if few:
            notes.append(f"fewer than 2 elementary effects for {', '.join(few)}")
        rng = np.random.default_rng(seed)
        z = NormalDist().inv_cdf(0.5 + confidence_level / 2)
        rows = []
        for e in effects:  # the bootstrap of mu* as SALib's (the same draws for complete trajectories)
            if len(e) < 2:
                rows.append((np.mean(np.abs(e)) if len(e) else math.nan, math.nan,
                             np.mean(e) if len(e) else math.nan, math.nan))
                continue
            resampled = e[rng.integers(len(e), size=(resamples, len(e)))]
            rows.append((np.mean(np.abs(e)), z * np.mean(np.abs(resampled), axis=1).std(ddof=1), np.mean(e),
                         np.std(e, ddof=1)))
        out = pd.DataFrame(rows, columns=["mu_star", "mu_star_conf", "mu", "sigma"])
        out.insert(0, "parameter", names)
        return out, int(np.isfinite(y).sum()), "; ".join(notes)
    from SALib.analyze import sobol

    failed = int(np.sum(~np.isfinite(y)))
    if failed:
        return pd.DataFrame({"parameter": names}), len(y) - failed, (f"{failed} of {len(y)} samples failed: Saltelli's design cannot lose a "
                                        "point, so this output is not analysed")
    res = sobol.analyze(salib_problem(names), y, calc_second_order=False, num_resamples=resamples, conf_level=confidence_level,
                        seed=seed)
    out = pd.DataFrame({"parameter": names, "S1": res["S1"], "S1_conf": res["S1_conf"], "ST": res["ST"],
                        "ST_conf": res["ST_conf"]})
    return out, len(y), ""


def morris_elementary_effects(unit_x: np.ndarray, y: np.ndarray, k: int) -> tuple[list, int, int]:
    """([elementary effects of each parameter], steps dropped, steps in all) of Morris trajectories
    of k + 1 consecutive points: each step moves one parameter by +/- Delta in the unit cube and
    gives EE = (y_after - y_before) / (u_after - u_before) (Morris 1991; SALib's EE for a complete
    trajectory).  A step with a failed run at either end is dropped, not its whole trajectory."""
    effects = [[] for _ in range(k)]
    dropped = steps = 0
    for start in range(0, len(y) - k, k + 1):
        for j in range(start, start + k):
            du = unit_x[j + 1] - unit_x[j]
            i = int(np.argmax(np.abs(du)))
            steps += 1
            if not (np.isfinite(y[j]) and np.isfinite(y[j + 1])):
                dropped += 1
                continue
            effects[i].append((y[j + 1] - y[j]) / du[i])
    return [np.asarray(e, dtype=float) for e in effects], dropped, steps


def sample_table(cfg: dict, study: str, table: pd.DataFrame) -> pd.DataFrame:
    """One row per sample point (study order): u_<parameter>, <parameter> and each output."""
    spec = cfg["studies"][study]
    sens = sensitivity_section(spec)
    rows = []
    by_point = {name: grp for name, grp in table.groupby("point", sort=False)}
    for point, coords, _ in sensitivity_design(cfg, spec):
        row = {"point": point}
        for pname, param in sens["parameters"].items():
            row[f"u_{pname}"] = coords[pname]
            row[pname] = unit_to_value(param, coords[pname])
        grp = by_point.get(point, pd.DataFrame(columns=table.columns))
        for oname, out in sens["outputs"].items():
            model, case, variant = out["run"].split("/")
            hit = grp[(grp.model == model) & (grp.case == case) & (grp.variant == variant)
                      & (grp.quantity == out["quantity"])]
            row[oname] = float(hit["value"].iloc[0]) if len(hit) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def analyse_study(cfg: dict, study: str, table: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(samples, indices, ranges) of one sensitivity study from its study_summary table."""
    spec = cfg["studies"][study]
    sens = sensitivity_section(spec)
    samples = sample_table(cfg, study, table)
    names = list(sens["parameters"])
    unit_x = samples[[f"u_{p}" for p in names]].to_numpy(float)
    units = dict(zip(zip(table.model, table.case, table.variant, table.quantity), table.unit))
    targets = {t["id"]: t for t in paper_targets()}
    index_frames, ranges = [], []
    for oname, out in sens["outputs"].items():
        model, case, variant = out["run"].split("/")
        unit = units.get((model, case, variant, out["quantity"]), "")
        y = samples[oname].to_numpy(float)
        idx, used, note = analyse(sens["method"], names, unit_x, y, resamples=sens["resamples"],
                                  confidence_level=sens["confidence_level"], seed=sens["seed"])
        idx = idx.reindex(columns=INDEX_COLUMNS)
        idx["parameter"] = names
        idx["keys"] = [", ".join(parameter_keys(p)) for p in sens["parameters"].values()]
        score = idx["mu_star"] if sens["method"] == "morris" else idx["ST"]
        idx["rank"] = score.rank(ascending=False, method="min")
        idx = idx.assign(study=study, method=sens["method"], output=oname, run=out["run"], quantity=out["quantity"],
                         unit=unit, samples_used=used, samples_failed=int(np.sum(~np.isfinite(y))), note=note)
        index_frames.append(idx[INDEX_COLUMNS])
        ranges.append(_range_row(study, oname, out, unit, samples, y, targets.get(out.get("target") or ""), names))
    return samples, pd.concat(index_frames, ignore_index=True), pd.DataFrame(ranges, columns=RANGE_COLUMNS)


def _range_row(study, oname, out, unit, samples, y, target, names) -> dict:
    finite = np.isfinite(y)
    row = {"study": study, "output": oname, "run": out["run"], "quantity": out["quantity"], "unit": unit,
           "target": out.get("target") or "", "paper_value": math.nan, "min": math.nan, "max": math.nan,
           "reaches_paper_value": "", "closest_sample": "", "closest_value": math.nan, "closest_parameters": "",
           "samples_used": int(finite.sum())}
    if finite.any():
        row["min"], row["max"] = float(np.min(y[finite])), float(np.max(y[finite]))
    if target is not None and target["value"] not in ("", None) and finite.any():
        paper = float(target["value"])
        row["paper_value"] = paper
        row["reaches_paper_value"] = "yes" if row["min"] <= paper <= row["max"] else "no"
        i = int(np.nanargmin(np.where(finite, np.abs(y - paper), np.inf)))
        row["closest_sample"] = samples["point"].iloc[i]
        row["closest_value"] = float(y[i])
        row["closest_parameters"] = "; ".join(f"{p}={samples[p].iloc[i]:.4g}" for p in names)
    return row


def dominant_parameters(indices: pd.DataFrame, output: str) -> list[tuple[str, float]]:
    """[(parameter, index)] of one output whose index (mu*, or ST) is at least DOMINANT_SHARE of the
    largest, largest first (at most three); [] when the output was not analysed."""
    sub = indices[indices.output == output]
    col = "mu_star" if (sub["method"] == "morris").all() else "ST"
    sub = sub[np.isfinite(sub[col].astype(float))]
    if sub.empty:
        return []
    top = float(sub[col].max())
    sub = sub.sort_values(col, ascending=False)
    return [(r.parameter, float(getattr(r, col))) for r in sub.itertuples()
            if top > 0 and float(getattr(r, col)) >= DOMINANT_SHARE * top][:3]


def sensitivity_figure(indices: pd.DataFrame):
    """Per output a panel of mu* (Morris) or S1 and ST (Sobol) per parameter with the intervals."""
    from matplotlib.figure import Figure

    outputs = list(dict.fromkeys(indices["output"]))
    cols = min(len(outputs), 3) or 1
    rows = math.ceil(len(outputs) / cols) or 1
    fig = Figure(figsize=(4.6 * cols, 3.4 * rows), dpi=100, layout="constrained")
    for i, oname in enumerate(outputs):
        sub = indices[indices.output == oname]
        ax = fig.add_subplot(rows, cols, i + 1)
        pos = np.arange(len(sub))
        if (sub["method"] == "morris").all():
            ax.barh(pos, sub["mu_star"].astype(float), xerr=sub["mu_star_conf"].astype(float), color="C0")
            ax.set_xlabel(f"mu* ({sub['unit'].iloc[0] or '-'} per range)")
        else:
            ax.barh(pos - 0.2, sub["S1"].astype(float), 0.4, xerr=sub["S1_conf"].astype(float), label="S1")
            ax.barh(pos + 0.2, sub["ST"].astype(float), 0.4, xerr=sub["ST_conf"].astype(float), label="ST")
            ax.set_xlabel("Sobol' index")
            ax.legend(fontsize=7)
        ax.set_yticks(pos, sub["parameter"], fontsize=7)
        ax.invert_yaxis()
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
        analysed = np.isfinite(sub[["mu_star", "ST"]].astype(float).to_numpy()).any()
        used, failed = int(sub["samples_used"].iloc[0]), int(sub["samples_failed"].iloc[0])
        ax.set_title(oname + ("" if analysed else " (not analysed)")
                     + (f"\n{failed} of {used + failed} samples failed" if failed else ""), fontsize=9)
    return fig


def write_sensitivity(cfg: dict, study: str, study_summary_csv, out_samples_csv, out_indices_csv, out_ranges_csv,
                      out_png) -> pd.DataFrame:
    """The four files of one sensitivity study (module docstring); returns the indices."""
    table = pd.read_csv(study_summary_csv, keep_default_na=False, na_values=[""])
    samples, indices, ranges = analyse_study(cfg, study, table)
    write_csv(Path(out_samples_csv), samples)
    write_csv(Path(out_indices_csv), indices)
    write_csv(Path(out_ranges_csv), ranges)
    write_figure(sensitivity_figure(indices), out_png)
    return indices

