"""The report section "The cytoskeleton readings": each reading of the paper beside the paper.

A reading is a discrete modelling choice the paper leaves open (config/README.md, topology
section), run as one point of a study whose name starts with ``readings``; each study writes
results/studies/<study>/study_summary.csv (long format: study, point, point_overrides, model,
case, variant, quantity, value, unit).  `readings_table` puts one row per reading (the suspended
cell's runs), under a first row with the paper's numbers (package data paper_targets.csv, loaded
as `endopipe.results.validation` loads it); `claim_sentences` says, claim by claim, which readings
reproduce the paper's finding and which cannot, and why, every number from the table:

a. "The prestress in AFs is balanced mainly by MTs but partly also by continuum parts and the
   extracellular matrix" (Introduction): reproduced where, in the prestressed hybrid state, the
   largest MT compression is at least the mean AF force; otherwise the AFs collapse against the
   continuum (the retained prestress fraction and the FA displacement show how far).
b. "... prestress (initial force without load) essential for the cell shape stability"
   (Section 2): reproduced only where every no_AF run fails to converge while the hybrid
   converges; a converging no_AF run keeps its shape without the prestress.
c. "the AFs play the dominating role, with a significant contribution of MTs under high tensile
   loads" (Conclusions): reproduced where tension no_MT / hybrid <= 1 - SIGNIFICANT_DROP
   (significant read as a 10% drop); otherwise the MTs' largest axial force at 50% elongation
   as a share of the cell's force shows that they carry almost nothing.
d. The knockout ratios of Section 3.6 and the Discussion (no_CSK 0.34 tension / 0.68
   compression, "66% lower", "some 32%"; no_AF 0.77 / 0.80, "approximately 23% and 20%"):
   the readings within the tolerance validation.tolerances.<id> of the config, the closest
   reading, and the range over all readings.

Forces in pN (the table's force columns in nN), displacements in um.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from endopipe.config.targets import paper_targets
from endopipe.results.html_parts import escape_html, figure_html, table_html, try_render
from endopipe.results.pictures.network import render_prestressed_network
from endopipe.results.validation import float_or_nan, tolerance_for

MODEL = "suspended"
CASES = ("tension", "compression")
SIGNIFICANT_DROP = 0.10  # claim c: "significant" read as a 10% drop of the force without MTs
NOT_RUN = ("The readings studies (enabled studies named readings*) have no study_summary.csv in this "
           "results tree: no reading can be compared with the paper.")

# (column, source, case, variant, quantity, scale); source "prestress": the hybrid run of the row's
# prestress case (tension if its hybrid has a prestressed state, else compression)
PRESTRESS_CASE = "prestress from"
COLUMNS = [
    ("FA displacement mean (um)", "prestress", None, "hybrid", "prestress_fa_displacement_mean_um", 1.0),
    ("AF prestress retained (fraction)", "prestress", None, "hybrid", "prestress_AF_force_fraction", 1.0),
    ("mean AF force (pN)", "prestress", None, "hybrid", "prestress_AF_force_mean_pN", 1.0),
    ("cell volume change (fraction)", "prestress", None, "hybrid", "prestress_cell_volume_change", 1.0),
    ("largest MT compression (pN)", "prestress", None, "hybrid", "prestress_MT_max_compression_pN", 1.0),
    ("tension: force at 50% (nN)", "run", "tension", "hybrid", "reaction_force_at_max", 1e-3),
    ("tension: no_AF/hybrid", "run", "tension", "no_AF", "force_ratio_to_hybrid", 1.0),
    ("tension: no_MT/hybrid", "run", "tension", "no_MT", "force_ratio_to_hybrid", 1.0),
    ("tension: no_IF/hybrid", "run", "tension", "no_IF", "force_ratio_to_hybrid", 1.0),
    ("tension: no_CSK/hybrid", "run", "tension", "no_CSK", "force_ratio_to_hybrid", 1.0),
    ("tension: nucleus eps1", "run", "tension", "hybrid", "nucleus_max_eps1", 1.0),
    ("tension: MT max |axial force| (pN)", "run", "tension", "hybrid", "MT_max_axial_force_pN", 1.0),
    ("tension: FAs bonded", "run", "tension", "hybrid", "fa_bonded_count", 1.0),
    ("compression: force at 50% (nN)", "run", "compression", "hybrid", "reaction_force_at_max", 1e-3),
    ("compression: no_AF/hybrid", "run", "compression", "no_AF", "force_ratio_to_hybrid", 1.0),
    ("compression: no_CSK/hybrid", "run", "compression", "no_CSK", "force_ratio_to_hybrid", 1.0),
    ("compression: nucleus eps1", "run", "compression", "hybrid", "nucleus_max_eps1", 1.0),
    ("compression: nucleus eps1 p99", "run", "compression", "hybrid", "nucleus_eps1_p99", 1.0),
    ("compression: FAs tied to a plate", "run", "compression", "hybrid", "fa_bonded_count", 1.0),
]
# the readings of the suspended compression's supports (study readings_compression) against the
# default, bonded plates with the pole free: point name -> what it is
SUPPORT_READINGS = {"frictionless_pole_pinned": "frictionless plates, the top pole pinned (the default before)",
                    "frictionless_pole_free": "frictionless plates, the pole free",
                    "held_plates_pole_free": "held plates, the pole free (the paper's literal reading)"}
TABLE_COLUMNS = ["reading", "what it changes", PRESTRESS_CASE, *[c[0] for c in COLUMNS],
                 "converged runs", "failed runs"]
RATIO_COLUMN = {(c[2], c[3]): c[0] for c in COLUMNS if c[4] == "force_ratio_to_hybrid"}
FORCE_COLUMN = {c[2]: c[0] for c in COLUMNS if c[4] == "reaction_force_at_max"}
CLAIM_QUOTES = {
    ("tension", "no_CSK"): '"66% lower" (Section 3.6)',
    ("compression", "no_CSK"): '"decreases by some 32%" (Section 3.6)',
    ("tension", "no_AF"): '"approximately 23%" lower (Discussion)',
    ("compression", "no_AF"): '"reduced the reaction force ... by 20%" (Section 3.6)',
}


# ---------------------------------------------------------------------------- the table
def _run_status(long: pd.DataFrame) -> dict:
    """{(case, variant): converged?} of one point's runs (a run without a 'converged' row counts
    as converged if it has any row)."""
    out = {}
    for (case, variant), grp in long.groupby(["case", "variant"], sort=False):
        conv = grp.loc[grp.quantity == "converged", "value"]
        out[(case, variant)] = bool(conv.iloc[0] == 1) if len(conv) else True
    return out


def _run_names(status: dict, converged: bool) -> str:
    names = [f"{c}/{v}" for (c, v), ok in status.items() if ok == converged]
    return ", ".join(names) if names else "none"


def readings_table(study_summaries: list[pd.DataFrame]) -> pd.DataFrame:
    """One row per reading (study point, in order of appearance) of the suspended cell, after a
    first row "paper" with the paper's numbers; NaN where a value is missing (not run, failed).
    Points of the same name in several studies (tension, compression) make one row."""
    frames = [df for df in study_summaries if df is not None and len(df)]
    rows = [_paper_row()]
    if not frames:
        return pd.DataFrame(rows, columns=TABLE_COLUMNS)
    data = pd.concat(frames, ignore_index=True)
    data = data[data["model"] == MODEL].copy()
    data["point_overrides"] = data["point_overrides"].fillna("").astype(str) if "point_overrides" in data else ""
    data["value"] = pd.to_numeric(data["value"], errors="coerce")
    for point in dict.fromkeys(data["point"]):
        long = data[data["point"] == point].drop_duplicates(["case", "variant", "quantity"])
        values = {(r.case, r.variant, r.quantity): r.value for r in long.itertuples()}
        overrides = [o for o in dict.fromkeys(long["point_overrides"]) if o]
        row = {"reading": point, "what it changes": "; ".join(overrides) or "nothing (the default readings)"}
        pre = next((c for c in CASES if any(k[0] == c and k[1] == "hybrid" and k[2].startswith("prestress_")
                                            for k in values)), None)
        row[PRESTRESS_CASE] = pre or ""
        for col, source, case, variant, quantity, scale in COLUMNS:
            key = (pre if source == "prestress" else case, variant, quantity)
            row[col] = values.get(key, math.nan) * scale
        status = _run_status(long)
        row["converged runs"] = _run_names(status, True)
        row["failed runs"] = _run_names(status, False)
        rows.append(row)
    return pd.DataFrame(rows, columns=TABLE_COLUMNS)


def _paper_row() -> dict:
    """The paper's numbers in the table's columns (only where paper_targets.csv has one)."""
    paper = {(t["model"], t["case"], t["variant"], t["quantity"]): float_or_nan(t["value"]) for t in paper_targets()}
    row = {"reading": "paper", "what it changes": "the paper's model (Sections 3.2, 3.6, Discussion)",
           PRESTRESS_CASE: "", "converged runs": "", "failed runs": ""}
    for col, source, case, variant, quantity, scale in COLUMNS:
        value = paper.get((MODEL, case, variant, quantity), math.nan) if source == "run" else math.nan
        row[col] = value * scale
    return row


# ---------------------------------------------------------------------------- the claims
def _names(items) -> str:
    items = list(items)
    return ", ".join(items) if items else "none"


def _readings(table: pd.DataFrame) -> pd.DataFrame:
    return table[table["reading"] != "paper"]


def claim_sentences(table: pd.DataFrame, cfg: dict) -> list[str]:
    """One sentence per claim (module docstring, a-d; d one per knockout ratio), computed from
    `readings_table`'s table; thresholds are stated in each sentence."""
    ours = _readings(table)
    if not len(ours):
        return [NOT_RUN]
    supports = _supports_sentence(ours, cfg)
    return [_claim_mt_balance(ours), _claim_shape_stability(ours), _claim_mt_tension(ours),
            *[_claim_ratio(table, cfg, case, variant)
              for case, variant in (("tension", "no_CSK"), ("compression", "no_CSK"),
                                    ("tension", "no_AF"), ("compression", "no_AF"))],
            *([supports] if supports else [])]


def _supports_sentence(ours: pd.DataFrame, cfg: dict) -> str:
    """What the plates' reading changes in compression: the default (its plates and pole as the
    config has them) against each support reading run, force, nucleus eps1 (peak, p99) and the
    no_CSK ratio; '' when no support reading was run."""
    by_name = ours.set_index("reading")
    if "default" not in by_name.index:
        return ""
    cols = ("compression: force at 50% (nN)", "compression: nucleus eps1", "compression: nucleus eps1 p99",
            "compression: no_CSK/hybrid")

    def figures(name):
        r = by_name.loc[name]
        if not np.isfinite(r[cols[0]]):
            return f"{name}: the hybrid failed ({r['failed runs']})"
        p99 = f" (p99 {r[cols[2]]:.3g})" if np.isfinite(r[cols[2]]) else ""
        return f"{name}: {r[cols[0]]:.4g} nN, nucleus eps1 {r[cols[1]]:.3g}{p99}, no_CSK/hybrid {r[cols[3]]:.3g}"

    others = [n for n in SUPPORT_READINGS if n in by_name.index]
    if not others:
        return ""
    c = cfg["cases"]["suspended"]["compression"]
    return (f"The plates in compression: the default ({c['plate_contact']} plates, pole {c['pole_support']}) gives "
            f"{figures('default').split(': ', 1)[1]}; against it "
            + "; ".join(f"{figures(n)} ({SUPPORT_READINGS[n]})" for n in others) + ".")


def _claim_mt_balance(ours: pd.DataFrame) -> str:
    mt, af = ours["largest MT compression (pN)"], ours["mean AF force (pN)"]
    known = np.isfinite(mt) & np.isfinite(af)
    yes = ours[known & (mt >= af)]
    no = ours[known & (mt < af)]

    def listed(rows):
        return _names(f"{r.reading} ({mt[i]:.3g} pN against {af[i]:.3g} pN)" for i, r in rows.iterrows())

    text = ('"The prestress in AFs is balanced mainly by MTs" (Introduction), read as: in the prestressed '
            "hybrid state the largest MT compression is at least the mean AF force. Reproduced by: "
            f"{listed(yes)}. Not reproduced by: {listed(no)}")
    if len(no):
        ref = no[no["reading"] == "default"]
        ref = ref if len(ref) else no.iloc[[0]]
        r = ref.iloc[0]
        text += (f": there the AF network collapses against the continuum instead of being held by the MTs "
                 f"({r['reading']}: the AFs keep {r['AF prestress retained (fraction)']:.1%} of the force their "
                 f"prestrain asks for, the FAs move {r['FA displacement mean (um)']:.3g} um on average, the cell "
                 f"volume changes by {r['cell volume change (fraction)']:+.1%})")
    unknown = ours[~known]
    if len(unknown):
        text += f". No prestressed hybrid state: {_names(unknown['reading'])}"
    return text + "."


def _runs(cell: str) -> set:
    return set() if cell in ("", "none") else {s.strip() for s in str(cell).split(",")}


def _claim_shape_stability(ours: pd.DataFrame) -> str:
    yes, no, unknown = [], [], []
    for _, r in ours.iterrows():
        ok, failed = _runs(r["converged runs"]), _runs(r["failed runs"])
        no_af_ok = sorted(x for x in ok if x.endswith("/no_AF"))
        no_af_failed = sorted(x for x in failed if x.endswith("/no_AF"))
        hybrid_ok = all(f"{x.split('/')[0]}/hybrid" in ok for x in no_af_failed)
        if no_af_ok:
            no.append(f"{r['reading']} ({', '.join(no_af_ok)} converged)")
        elif no_af_failed and hybrid_ok:
            yes.append(f"{r['reading']} ({', '.join(no_af_failed)} failed, hybrid converged)")
        else:
            unknown.append(r["reading"])
    text = ('The prestress "essential for the cell shape stability" (Section 2), read as: every no_AF run fails '
            f"to converge while the hybrid converges. Reproduced by: {_names(yes)}. Not reproduced by: {_names(no)}"
            + (": without the prestress the continuum alone keeps the shape (no_AF converges)" if no else ""))
    if unknown:
        text += f". Cannot tell (no no_AF run, or its hybrid failed too): {_names(unknown)}"
    return text + "."


def _claim_mt_tension(ours: pd.DataFrame) -> str:
    limit = 1.0 - SIGNIFICANT_DROP
    ratio = ours["tension: no_MT/hybrid"]
    known = np.isfinite(ratio)
    yes = ours[known & (ratio <= limit)]
    no = ours[known & (ratio > limit)]
    text = ('"a significant contribution of MTs under high tensile loads" (Conclusions), with significant read as a '
            f"{SIGNIFICANT_DROP:.0%} drop: tension no_MT/hybrid <= {limit:g}. ")
    if known.any():
        text += (f"Reproduced by: {_names(f'{r.reading} ({ratio[i]:.3g})' for i, r in yes.iterrows())}. Not "
                 f"reproduced by: {_names(f'{r.reading} ({ratio[i]:.3g})' for i, r in no.iterrows())}")
    else:
        text += "No reading has a converged tension no_MT run beside its hybrid, so none can be tested"
    share = ours["tension: MT max |axial force| (pN)"] / (1e3 * ours["tension: force at 50% (nN)"])
    untested = ours[~known]
    why = [f"{r.reading} {ours.at[i, 'tension: MT max |axial force| (pN)']:.3g} pN = {share[i]:.2%}"
           + (f", {ours.at[i, 'tension: FAs bonded']:.0f} FAs bonded to the pipettes"
              if np.isfinite(ours.at[i, "tension: FAs bonded"]) else "")
           for i, r in pd.concat([no, untested]).iterrows() if np.isfinite(share[i])]
    if why:
        small = bool((share[pd.concat([no, untested]).index].dropna() < SIGNIFICANT_DROP).all())
        text += (("; the" if len(no) else ". The") + " largest MT axial force at 50% elongation as a share of the "
                 f"cell's force there: {'; '.join(why)}"
                 + (f"; every share is below the {SIGNIFICANT_DROP:.0%} the claim needs: the MTs are slack, or "
                    "anchored at FAs the load does not reach" if small else
                    f"; where a share is {SIGNIFICANT_DROP:.0%} or more without the drop, the continuum takes up "
                    "the MTs' force when they are removed"))
    if len(untested) and known.any():
        text += f". No converged no_MT run (not tested): {_names(untested['reading'])}"
    return text + "."


def _ratio_target(case: str, variant: str) -> dict | None:
    for t in paper_targets():
        if (t["model"], t["case"], t["variant"], t["quantity"]) == (MODEL, case, variant, "force_ratio_to_hybrid"):
            return t
    return None


def _claim_ratio(table: pd.DataFrame, cfg: dict, case: str, variant: str) -> str:
    t = _ratio_target(case, variant)
    col = RATIO_COLUMN[(case, variant)]
    if t is None:
        return f"{col}: the paper gives no number."
    paper = float_or_nan(t["value"])
    tol, rule = tolerance_for(cfg["validation"], t["id"], paper, float_or_nan(t["plus_minus"]))
    source = (f"validation.tolerances.{t['id']}" if t["id"] in cfg["validation"].get("tolerances", {})
              else rule)
    ours = _readings(table)
    ratio = pd.to_numeric(ours[col], errors="coerce")
    known = ours[np.isfinite(ratio)]
    head = (f"{col}: paper {paper:g}, {CLAIM_QUOTES.get((case, variant), t['where_in_paper'])}; tolerance "
            f"+/-{tol:g} ({source})")
    if not len(known):
        return f"{head}: no reading has a converged {case} {variant} run beside its hybrid, so none can be compared."
    r = ratio[known.index]
    within = known[(r - paper).abs() <= tol]
    outside = known[(r - paper).abs() > tol]
    closest = (r - paper).abs().idxmin()
    low, high = r.idxmin(), r.idxmax()
    text = (f"{head}. Within it: {_names(f'{x.reading} ({r[i]:.3g})' for i, x in within.iterrows())}. Outside "
            f"it: {_names(f'{x.reading} ({r[i]:.3g})' for i, x in outside.iterrows())}. Closest: "
            f"{r[closest]:.3g} ({known.at[closest, 'reading']}, {r[closest] - paper:+.3g} from the paper); "
            f"lowest any reading reaches: {r[low]:.3g} ({known.at[low, 'reading']}), highest "
            f"{r[high]:.3g} ({known.at[high, 'reading']}). The removed components carry {1 - paper:.0%} of the "
            f"hybrid's force in the paper, at most {1 - r[low]:.0%} in ours")
    missing = ours[~np.isfinite(ratio)]
    if len(missing):
        text += f". Not compared (not run, or it or its hybrid failed): {_names(missing['reading'])}"
    return text + "."


# ---------------------------------------------------------------------------- the section
def readings_studies(cfg: dict) -> list[str]:
    """Names of the enabled studies whose name starts with 'readings', in config order."""
    return [name for name, spec in (cfg.get("studies") or {}).items()
            if name.startswith("readings") and (spec or {}).get("enabled", True)]


def load_study_summaries(cfg: dict, results_dir) -> tuple[list[pd.DataFrame], list[str]]:
    """(study_summary.csv of each readings study found under results_dir/studies, names not found)."""
    frames, missing = [], []
    for name in readings_studies(cfg):
        path = Path(results_dir) / "studies" / name / "study_summary.csv"
        if path.exists():
            frames.append(pd.read_csv(path))
        else:
            missing.append(name)
    return frames, missing


def readings_section(cfg: dict, results_dir, out_dir) -> tuple[str, list[str]]:
    """The report's section "The cytoskeleton readings" as HTML, and the warnings of its pictures.

    Pictures (out_dir/figures/network_suspended_<case>.png) of the main tree's suspended hybrid
    runs, results/runs/suspended/<case>/hybrid/prestressed.vtu, where they exist."""
    results, out = Path(results_dir), Path(out_dir)
    frames, missing = load_study_summaries(cfg, results)
    table = readings_table(frames)
    studies = readings_studies(cfg)
    parts = ["<h2 id='readings'>The cytoskeleton readings</h2>"
             "<p>Each reading is a discrete modelling choice the paper leaves open (config/README.md, topology "
             "section), run as one point of the studies " + (escape_html(", ".join(studies)) or "(none in this config)")
             + " on their own mesh; the first row holds the paper's numbers where it gives them. Blank: not run, "
             "or the run failed (see the last column).</p>"]
    if missing:
        parts.append(f"<p class='note'>Not run yet: {escape_html(', '.join(missing))}.</p>")
    parts.append("<div class='scroll'>" + table_html(table) + "</div>")
    parts.append("<ul>" + "".join(f"<li>{escape_html(s)}</li>" for s in claim_sentences(table, cfg)) + "</ul>")
    warnings, figures = [], []
    for case in CASES:
        vtu = results / "runs" / MODEL / case / "hybrid" / "prestressed.vtu"
        if not vtu.exists():
            continue
        png = out / "figures" / f"network_{MODEL}_{case}.png"
        err = try_render(render_prestressed_network, vtu, png)
        if err:
            warnings.append(f"prestressed network of {MODEL}/{case}: {err}")
        else:
            figures.append(figure_html(png.relative_to(out).as_posix(), f"{MODEL} {case} hybrid (main config): the "
                                "cytoskeleton undeformed, and prestressed coloured by axial force"))
    if figures:
        parts.append("<div class='grid'>" + "".join(figures) + "</div>")
    return "".join(parts), warnings
