"""The infinite layer against finite ones: the periodic cell beside the centre cells of the
7- and 19-cell patches and the isolated cell, from the study `validation.monolayer_boundary_study`
(its points: `periodic`, the reference, then `patch_7`, `patch_19`; its runs: the monolayer's
shear, biaxial and shear_stretch cases and the flat cell's wall_shear and biaxial, the
isolated cell's counterparts of the first two).

For each case, variant and quantity the table gives the four values, each patch's difference
from the periodic cell, and the fewest rings whose centre cell is within `WITHIN` of it: how
big a patch must be before its centre is the interior of a confluent endothelium.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

WITHIN = 0.05  # the "within 5%"
PATCHES = {"patch_7": 1, "patch_19": 2}  # study point -> rings
#: (monolayer case, the isolated cell's case of the same load, or None: the flat cell has none)
CASES = (("shear", "wall_shear"), ("biaxial", "biaxial"), ("shear_stretch", None))
EVERY_CASE = tuple(case for case, _ in CASES)
#: (the monolayer's quantity, the isolated cell's, what it is, the cases it is compared in); the
#: centre cell's substrate force under an equibiaxial stretch is zero by symmetry, so not there
QUANTITIES = (
    ("centre_cell_nucleus_max_eps1", "nucleus_max_eps1", "nucleus eps1, peak", EVERY_CASE),
    ("centre_cell_nucleus_eps1_p99", "nucleus_eps1_p99", "nucleus eps1, 99th percentile", EVERY_CASE),
    ("centre_cell_cytoplasm_max_shear_strain", "cytoplasm_max_shear_strain", "cytoplasm |gamma_xz|, peak",
     EVERY_CASE),
    ("centre_cell_substrate_force_x_pN", "substrate_shear_force_pN", "x force on the substrate (pN)",
     ("shear", "shear_stretch")),
    ("centre_cell_junction_normal_traction_peak_Pa", None, "centre cell's junctions: normal traction, peak (Pa)",
     EVERY_CASE),
    ("centre_cell_junction_shear_traction_peak_Pa", None, "centre cell's junctions: shear traction, peak (Pa)",
     EVERY_CASE),
)


def boundary_comparison(study: pd.DataFrame) -> pd.DataFrame:
    """One row per (case, variant, quantity) of the study's summary (`study_summary.csv`)."""
    def value(point, model, case, variant, quantity):
        hit = study[(study.point == point) & (study.model == model) & (study.case == case)
                    & (study.variant == variant) & (study.quantity == quantity)]
        return float(hit["value"].iloc[0]) if len(hit) else np.nan

    rows = []
    for case, single_case in CASES:
        variants = sorted(set(study[(study.model == "monolayer") & (study.case == case)].variant))
        for variant in variants:
            for quantity, single_quantity, label, compared_in in QUANTITIES:
                if case not in compared_in:
                    continue
                periodic = value("periodic", "monolayer", case, variant, quantity)
                if not np.isfinite(periodic):
                    continue
                row = {"case": case, "variant": variant, "quantity": label, "periodic": periodic}
                for point in PATCHES:
                    row[point] = value(point, "monolayer", case, variant, quantity)
                row["isolated"] = (value("periodic", "flat", single_case, variant, single_quantity)
                                   if single_quantity and single_case else np.nan)
                for point in (*PATCHES, "isolated"):
                    row[f"{point}_vs_periodic"] = _relative(row[point], periodic)
                row["rings_within_5pct"] = rings_within(row)
                rows.append(row)
    return pd.DataFrame(rows)


def _relative(value: float, reference: float) -> float:
    if not (np.isfinite(value) and np.isfinite(reference)) or reference == 0.0:
        return np.nan
    return value / reference - 1.0


def rings_within(row: dict) -> str:
    """The fewest rings whose patch centre is within WITHIN of the periodic cell, and stays so
    with more rings: '1', '2', '> 2' (neither), or '' (a patch point missing)."""
    diffs = [row.get(f"{point}_vs_periodic", np.nan) for point in PATCHES]
    if not all(np.isfinite(d) for d in diffs):
        return ""
    for k, rings in enumerate(PATCHES.values()):
        if all(abs(d) <= WITHIN for d in diffs[k:]):
            return str(rings)
    return f"> {max(PATCHES.values())}"
