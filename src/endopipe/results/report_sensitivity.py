"""The report's section "What the numbers depend on": every sensitivity study of the config.

Per study: what was sampled (parameters, ranges, keys), how many points and how many of their
runs failed; per output one sentence naming its dominant parameters (index at least half the
largest, `endopipe.results.sensitivity.dominant_parameters`); the range each output reached
against the paper's value (does any sampled point reach it, and where); the bar chart; and the
study's CSV tables, copied beside the page.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import pandas as pd

from endopipe.config.sensitivity import bounds_of, parameter_keys, sensitivity_section
from endopipe.results.html_parts import escape_html, figure_html, format_cell, table_html
from endopipe.results.sensitivity import dominant_parameters

TABLES = ("sensitivity_samples.csv", "sensitivity_indices.csv", "sensitivity_ranges.csv")


def dependence_section(cfg: dict, results: Path, out: Path) -> str:
    """The section's HTML ('' when the config has no sensitivity study)."""
    studies = {name: spec for name, spec in (cfg.get("studies") or {}).items()
               if spec.get("sensitivity") and spec.get("enabled", True)}
    if not studies:
        return ""
    parts = ["<h2 id='sensitivity'>What the numbers depend on</h2>",
             "<p>Global sensitivity of the paper's numbers to the parameters it gives loosely or not at all "
             "(config/README.md, \"Sensitivity studies\"). Morris: mu* is the mean absolute change of the output "
             "when a parameter moves across its range (in the output's unit), sigma its spread (interactions, "
             "non-linearity). Sobol': S1 the share of the output's variance a parameter explains alone, ST with "
             "all its interactions.</p>"]
    for name, spec in studies.items():
        parts.append(_study_part(name, spec, results / "studies" / name, out))
    return "".join(parts)


def _study_part(name: str, spec: dict, folder: Path, out: Path) -> str:
    sens = sensitivity_section(spec)
    head = (f"<h3>{escape_html(name)} ({escape_html(sens['method'])})</h3>"
            f"<p>{escape_html(spec.get('description', ''))}</p>")
    if not (folder / "sensitivity_indices.csv").exists():
        return head + "<p>not run yet</p>"
    indices = pd.read_csv(folder / "sensitivity_indices.csv", keep_default_na=False, na_values=[""])
    ranges = pd.read_csv(folder / "sensitivity_ranges.csv", keep_default_na=False, na_values=[""])
    samples = pd.read_csv(folder / "sensitivity_samples.csv")
    params = pd.DataFrame([{"parameter": p, "keys": ", ".join(parameter_keys(v)),
                            "range" if "range" in v else "times": f"[{bounds_of(v)[0]:g}, {bounds_of(v)[1]:g}]",
                            "distribution": v.get("distribution", "uniform"), "ratio_to": v.get("ratio_to", ""),
                            "why": v.get("why", "")} for p, v in sens["parameters"].items()]).fillna("")
    size = (f"{sens['samples']} trajectories of {len(sens['parameters']) + 1} points" if sens["method"] == "morris"
            else f"base sample N = {sens['samples']}, N (k + 2) points")
    parts = [head, f"<p>{len(samples)} sample points ({size}), seed {sens['seed']}, runs "
                   f"{escape_html(', '.join(spec['runs']))}.</p>", table_html(params)]
    parts.append("<ul>" + "".join(f"<li>{escape_html(s)}</li>" for s in dominance_sentences(indices, ranges))
                 + "</ul>")
    shown = ranges[["output", "run", "quantity", "unit", "target", "paper_value", "min", "max",
                    "reaches_paper_value", "closest_value", "closest_parameters", "samples_used"]]
    parts.append("<p>The range each output reached over the sample, against the paper's value where it names "
                 "one (the closest sample's parameters beside it):</p><div class='scroll'>" + table_html(shown)
                 + "</div>")
    parts.append(_failed_samples_html(samples, sens))
    png = folder / "sensitivity.png"
    if png.exists():
        shutil.copyfile(png, out / "figures" / f"sensitivity_{name}.png")
        parts.append(figure_html(f"figures/sensitivity_{name}.png", f"{name}: indices per output"))
    tables = out / "sensitivity" / name
    tables.mkdir(parents=True, exist_ok=True)
    for file_name in TABLES:
        shutil.copyfile(folder / file_name, tables / file_name)
    parts.append("<p>Tables: " + ", ".join(f"<a href='sensitivity/{escape_html(name)}/{f}'>{f}</a>" for f in TABLES)
                 + "</p>")
    return "".join(parts)


def _failed_samples_html(samples: pd.DataFrame, sens: dict) -> str:
    """Where in the sampled space runs failed: each sample with a missing output, its parameter
    values and the outputs it lacks."""
    outputs = list(sens["outputs"])
    missing = samples[outputs].isna()
    failed = samples[missing.any(axis=1)]
    if failed.empty:
        return "<p>Every run of every sample converged.</p>"
    table = failed[["point", *sens["parameters"]]].copy()
    table["missing_outputs"] = [", ".join(o for o in outputs if missing.at[i, o]) for i in failed.index]
    return (f"<p>{len(failed)} of {len(samples)} samples lack an output (a run failed there; Morris drops the "
            "steps at such a sample, Sobol leaves the output unanalysed). Their parameters:</p>"
            "<div class='scroll'>" + table_html(table) + "</div>")


def dominance_sentences(indices: pd.DataFrame, ranges: pd.DataFrame) -> list[str]:
    """One sentence per output: its dominant parameters, and its sampled range against the paper's value."""
    out = []
    for r in ranges.itertuples():
        top = dominant_parameters(indices, r.output)
        sub = indices[indices.output == r.output]
        col = "mu*" if (sub["method"] == "morris").all() else "ST"
        unit = "" if col == "ST" else f" {r.unit}" if isinstance(r.unit, str) and r.unit not in ("", "1") else ""
        what = f"{r.output} ({r.quantity} of {r.run})"
        if not top:
            note = sub["note"].iloc[0] if len(sub) and isinstance(sub["note"].iloc[0], str) else ""
            out.append(f"{what}: not analysed ({note or 'no index'}).")
            continue
        conf = dict(zip(sub["parameter"], sub["mu_star_conf" if col == "mu*" else "ST_conf"].astype(float)))
        named = ", then ".join(f"{p} ({col} {format_cell(v)}{unit}"
                               + (", from one elementary effect" if col == "mu*" and math.isnan(conf[p]) else "")
                               + ")" for p, v in top)
        text = f"{what} is decided by {named}."
        if r.target:
            reach = ("reaches" if r.reaches_paper_value == "yes" else "does not reach")
            text += (f" Its sampled range {format_cell(r.min)} to {format_cell(r.max)} {reach} the paper's "
                     f"{format_cell(r.paper_value)} ({r.target}).")
        out.append(text)
    return out
