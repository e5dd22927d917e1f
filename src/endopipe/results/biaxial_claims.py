"""Two published claims about biaxial stretch, tested on study results (validation rows
``claim_*``; the report's section "Beyond the paper: biaxial stretch").

1. **Compression as stretch.**  The paper's discussion: "compression (in radial direction)
   represents an approximate equivalent of biaxial tension.  However, this holds accurately only
   for homogeneous, isotropic, and incompressible materials".  The study
   `validation.compression_as_stretch_study` runs each flat biaxial run beside the flat
   compression to the thickness strain the same stretch gives an incompressible solid,
   lambda_z = 1 / (lambda_x lambda_y) (`cases.flat.compression.compression_from_biaxial`).  For
   a homogeneous incompressible slab with sliding faces the two are one deformation, F =
   diag(l, l, 1/l^2), differing only by a hydrostatic pressure (tests/test_biaxial.py), so every
   strain agrees exactly; how far the cell is from that is the answer.  Per study point, variant
   and quantity: (compression - stretch) / |stretch|.
2. **Modulus insensitivity.**  An image-based neo-Hookean study of endothelial cells on a
   substrate stretched 15% (EURASIP J. Adv. Signal Process. 2010, article 616091): under a
   prescribed substrate stretch the cell's deformation hardly depends on the absolute elastic
   modulus, but it does on the ratio of nuclear to cytoplasmic modulus.  The study
   `validation.modulus_insensitivity_study` has the points `default`, `moduli_x0.5`,
   `moduli_x2` (cytoplasm and nucleus scaled together) and `nucleus_ratio_x0.5`,
   `nucleus_ratio_x2` (the nucleus alone).  A displacement-driven body whose every material
   scales by one factor deforms identically (the equilibrium equations are linear in the
   moduli); the membrane and the cytoskeleton's prestress do not scale, which is what the
   hybrid's row measures.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

#: Nucleus strains the verdicts compare (peaks and the 1st / 99th percentiles by volume).
NUCLEUS_STRAINS = ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01")
#: Quantities of the compression-as-stretch table: the nucleus strains, the cell's volume change
#: from the prestressed state, filament forces and slack counts.
EQUIVALENCE_QUANTITIES = NUCLEUS_STRAINS + (
    "cell_volume_change", "AF_max_force_pN", "AF_slack_count", "IF_max_force_pN", "IF_slack_count",
    "MT_max_axial_force_pN", "MT_max_bending_moment_pN_um")
EQUIVALENCE_COLUMNS = ["point", "variant", "quantity", "unit", "biaxial", "compression", "difference",
                       "relative_difference", "biaxial_stretch_x", "biaxial_stretch_y", "compression_to"]
#: The modulus study's points: the reference, the moduli scaled together, the ratio changed.
MODULUS_REFERENCE = "default"
MODULUS_SCALED = ("moduli_x0.5", "moduli_x2")
MODULUS_RATIO = ("nucleus_ratio_x0.5", "nucleus_ratio_x2")
MODULUS_QUANTITIES = NUCLEUS_STRAINS + ("cell_volume_change", "reaction_force_at_max")
MODULUS_COLUMNS = ["variant", "point", "quantity", "unit", "value", "reference_value", "relative_change"]


def read_study_summary(path) -> pd.DataFrame | None:
    """A study's study_summary.csv, or None when `path` is None or the file does not exist (the
    study is not in this config, or has not run)."""
    return pd.read_csv(path) if path is not None and Path(path).exists() else None


def _relative(value: float, reference: float) -> float:
    return (value - reference) / abs(reference) if np.isfinite(reference) and reference != 0 else math.nan


def _values(study_summary: pd.DataFrame, point: str, case: str, variant: str) -> pd.DataFrame:
    rows = study_summary[(study_summary.point == point) & (study_summary.model == "flat")
                         & (study_summary.case == case) & (study_summary.variant == variant)]
    return rows.set_index("quantity")


def equivalence_table(study_summary: pd.DataFrame) -> pd.DataFrame:
    """One row per (point, variant, quantity) with both a flat biaxial and a flat compression run:
    their values, difference and (compression - biaxial) / |biaxial|."""
    rows = []
    for point in dict.fromkeys(study_summary["point"]):
        at_point = study_summary[study_summary.point == point]
        variants = [v for v in dict.fromkeys(at_point["variant"])
                    if {"biaxial", "compression"} <= set(at_point[at_point.variant == v]["case"])]
        for variant in variants:
            stretch, squeeze = _values(at_point, point, "biaxial", variant), _values(at_point, point, "compression", variant)
            for quantity in EQUIVALENCE_QUANTITIES:
                if quantity not in stretch.index or quantity not in squeeze.index:
                    continue
                a, b = float(stretch.at[quantity, "value"]), float(squeeze.at[quantity, "value"])
                rows.append({"point": point, "variant": variant, "quantity": quantity,
                             "unit": stretch.at[quantity, "unit"], "biaxial": a, "compression": b,
                             "difference": b - a, "relative_difference": _relative(b, a),
                             "biaxial_stretch_x": float(stretch.at["stretch_x", "value"]),
                             "biaxial_stretch_y": float(stretch.at["stretch_y", "value"]),
                             "compression_to": float(squeeze.at["max_deformation", "value"])})
    return pd.DataFrame(rows, columns=EQUIVALENCE_COLUMNS)


def modulus_table(study_summary: pd.DataFrame) -> pd.DataFrame:
    """One row per (variant, point, quantity) of the flat biaxial runs: the value and its change
    relative to the `default` point."""
    rows = []
    runs = study_summary[(study_summary.model == "flat") & (study_summary.case == "biaxial")]
    for variant in dict.fromkeys(runs["variant"]):
        reference = _values(runs, MODULUS_REFERENCE, "biaxial", variant)
        for point in MODULUS_SCALED + MODULUS_RATIO:
            values = _values(runs, point, "biaxial", variant)
            for quantity in MODULUS_QUANTITIES:
                if quantity not in values.index or quantity not in reference.index:
                    continue
                v, r = float(values.at[quantity, "value"]), float(reference.at[quantity, "value"])
                rows.append({"variant": variant, "point": point, "quantity": quantity,
                             "unit": values.at[quantity, "unit"], "value": v, "reference_value": r,
                             "relative_change": _relative(v, r)})
    return pd.DataFrame(rows, columns=MODULUS_COLUMNS)


def largest_change(table: pd.DataFrame, column: str, **where) -> tuple[float, str]:
    """(largest |table[column]| over the nucleus strains of the rows matching `where`, the row's
    label 'quantity at point'); NaN when none is finite."""
    rows = table[table["quantity"].isin(NUCLEUS_STRAINS)]
    for key, value in where.items():
        rows = rows[rows[key].isin(value if isinstance(value, (list, tuple)) else [value])]
    rows = rows[np.isfinite(rows[column].astype(float))]
    if rows.empty:
        return math.nan, ""
    worst = rows.loc[rows[column].abs().idxmax()]
    return float(abs(worst[column])), f"{worst['quantity']} at {worst.get('point', '')}".strip()


def equivalence_verdict(table: pd.DataFrame, variant: str, tolerance: float) -> dict:
    """The compression-as-stretch verdict of one variant at the study's first point: "agrees"
    when every nucleus strain of the compression is within `tolerance` (relative) of the
    stretch's; {"ours": largest |relative difference|, "verdict", "point", "detail"}."""
    if table.empty or variant not in set(table["variant"]):
        return {"ours": math.nan, "verdict": "not computed", "point": "", "detail": f"no {variant} pair"}
    point = table["point"].iloc[0]
    worst, label = largest_change(table, "relative_difference", point=point, variant=variant)
    rows = table[(table.point == point) & (table.variant == variant) & table.quantity.isin(NUCLEUS_STRAINS)]
    detail = ", ".join(f"{r.quantity} {r.biaxial:.4g} vs {r.compression:.4g} ({r.relative_difference:+.1%})"
                       for r in rows.itertuples())
    others = [f"{p}: largest {largest_change(table, 'relative_difference', point=p, variant=variant)[0]:.1%}"
              for p in dict.fromkeys(table["point"]) if p != point]
    verdict = "not computed" if not np.isfinite(worst) else ("agrees" if worst <= tolerance else "differs")
    return {"ours": worst, "verdict": verdict, "point": point,
            "detail": f"point {point}, stretch vs compression: {detail}; largest at {label}"
                      + (f"; other points ({', '.join(others)})" if others else "")}


def modulus_verdict(table: pd.DataFrame, variant: str, tolerance: float) -> dict:
    """The modulus-insensitivity verdict of one variant: "agrees" when no nucleus strain moves by
    more than `tolerance` (relative) with the moduli scaled together and each nucleus-ratio point
    moves one by more; {"ours": largest change with the moduli scaled together, "ratio": the
    smaller of the ratio points' largest changes, "verdict", "detail"}."""
    rows = table[table.variant == variant]
    scaled, scaled_label = largest_change(rows, "relative_change", point=MODULUS_SCALED)
    ratio_each = [largest_change(rows, "relative_change", point=p)[0] for p in MODULUS_RATIO]
    ratio = min(ratio_each) if ratio_each and all(np.isfinite(ratio_each)) else math.nan
    if not (np.isfinite(scaled) and np.isfinite(ratio)):
        return {"ours": scaled, "ratio": ratio, "verdict": "not computed", "detail": f"no complete {variant} study"}
    verdict = "agrees" if scaled <= tolerance < ratio else "differs"
    return {"ours": scaled, "ratio": ratio, "verdict": verdict,
            "detail": f"moduli scaled together by 0.5 and 2: largest nucleus-strain change {scaled:.1%} "
                      f"({scaled_label}); nucleus/cytoplasm ratio scaled by 0.5 and 2: "
                      + ", ".join(f"{p} {c:.1%}" for p, c in zip(MODULUS_RATIO, ratio_each))}


def equivalence_sentence(table: pd.DataFrame, tolerance: float) -> str:
    """The compression-as-stretch verdict in one sentence, from the hybrid and no_CSK pairs of the
    study's first point ('' without a hybrid pair)."""
    hybrid = equivalence_verdict(table, "hybrid", tolerance)
    if hybrid["verdict"] == "not computed":
        return ""
    rows = table[(table.point == hybrid["point"]) & (table.variant == "hybrid")].set_index("quantity")

    def magnitude(quantity):  # |compression| / |stretch| - 1
        if quantity not in rows.index:
            return math.nan
        return abs(float(rows.at[quantity, "compression"])) / abs(float(rows.at[quantity, "biaxial"])) - 1.0

    volume = (f", and the cell's volume changes by {rows.at['cell_volume_change', 'compression']:+.1%} against "
              f"{rows.at['cell_volume_change', 'biaxial']:+.1%}" if "cell_volume_change" in rows.index else "")
    no_csk = equivalence_verdict(table, "no_CSK", tolerance)
    without = (f"; without the cytoskeleton the largest difference is {no_csk['ours']:.0%}"
               if np.isfinite(no_csk["ours"]) else "")
    others = []
    for point in [p for p in dict.fromkeys(table["point"]) if p != hybrid["point"]]:
        worst = {v: largest_change(table, "relative_difference", point=point, variant=v)[0] for v in ("hybrid", "no_CSK")}
        others.append(f"{point} {worst['hybrid']:.0%} (no_CSK {worst['no_CSK']:.0%})")
    without += f"; largest at the other points: {', '.join(others)}" if others else ""
    stretch = float(rows["biaxial_stretch_x"].iloc[0])
    squeeze = float(rows["compression_to"].iloc[0])
    is_or_not = "is" if hybrid["verdict"] == "agrees" else "is not"
    return (f"For this cell, flat compression to {squeeze:.2%} {is_or_not} an approximate equivalent of "
            f"{stretch:.0%} biaxial stretch (tolerance {tolerance:.0%}): against the stretch its nucleus eps1 is "
            f"{magnitude('nucleus_max_eps1'):+.0%} and |eps3| {magnitude('nucleus_min_eps3'):+.0%} (point "
            f"{hybrid['point']})"
            f"{volume}{without}.")


def modulus_sentence(table: pd.DataFrame, tolerance: float) -> str:
    """The modulus-insensitivity verdict in one sentence ('' without a no_CSK study)."""
    own = modulus_verdict(table, "no_CSK", tolerance)
    if own["verdict"] == "not computed":
        return ""
    hybrid = modulus_verdict(table, "hybrid", tolerance)
    with_csk = (f"; with the prestressed cytoskeleton {hybrid['ours']:.1%} and {hybrid['ratio']:.1%}"
                if hybrid["verdict"] != "not computed" else "")
    holds = own["ours"] <= tolerance
    ratio_holds = own["ratio"] > tolerance
    return (f"Under a prescribed stretch the nucleus strains {'hardly' if holds else 'do'} depend on the "
            f"absolute moduli (at most {own['ours']:.1%} for a factor 0.5 or 2, no cytoskeleton) and "
            f"{'do' if ratio_holds else 'barely'} depend on the nucleus/cytoplasm ratio (at least "
            f"{own['ratio']:.1%} for a factor 0.5 or 2; threshold {tolerance:.0%}){with_csk}: the claim "
            f"{'holds' if own['verdict'] == 'agrees' else 'does not hold in full'} for this cell.")
