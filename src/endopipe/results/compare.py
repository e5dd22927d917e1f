"""Two results trees side by side (`endopipe compare TREE_A TREE_B`): every quantity of every run
that differs between them, with its relative change, and the config keys that differ.

A tree is a folder with summary.csv (model, case, variant, quantity, value, unit) and, where
the workflow wrote it, config.resolved.yaml.  A quantity differs when |b - a| > rtol max(|a|,
|b|) + atol (so round-off can be ignored); a run or quantity present in one tree only is listed
with the other value empty.  relative_change = (b - a) / |a| (empty where a = 0).
"""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import yaml

KEY = ["model", "case", "variant", "quantity"]
QUANTITY_COLUMNS = [*KEY, "unit", "value_a", "value_b", "change", "relative_change"]
CONFIG_COLUMNS = ["key", "value_a", "value_b"]


class CompareError(Exception):
    """A tree without its summary.csv (the message names it and the fix)."""


def _summary(tree: Path) -> pd.DataFrame:
    path = tree / "summary.csv"
    if not path.exists():
        raise CompareError(f"{tree}: no summary.csv; give a results tree (e.g. results or results/ci) whose runs "
                           "have been collected (snakemake -j2 <tree>/summary.csv)")
    return pd.read_csv(path)


def _flat(d, prefix=""):
    """{dotted key: leaf value} of a nested mapping (lists are leaves)."""
    out = {}
    for k, v in (d or {}).items():
        if isinstance(v, dict) and v:
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def compare_quantities(tree_a, tree_b, rtol: float = 1e-9, atol: float = 0.0) -> pd.DataFrame:
    """Every run quantity that differs between the trees (QUANTITY_COLUMNS), sorted by run."""
    a, b = _summary(Path(tree_a)), _summary(Path(tree_b))
    both = a.merge(b, on=KEY, how="outer", suffixes=("_a", "_b"))
    rows = []
    for r in both.itertuples(index=False):
        va, vb = float(r.value_a), float(r.value_b)
        unit = r.unit_a if isinstance(r.unit_a, str) else r.unit_b
        if math.isfinite(va) and math.isfinite(vb):
            if abs(vb - va) <= rtol * max(abs(va), abs(vb)) + atol:
                continue
            change = vb - va
            rel = change / abs(va) if va != 0 else math.nan
        elif math.isnan(va) and math.isnan(vb):
            continue
        else:
            change = rel = math.nan
        rows.append({"model": r.model, "case": r.case, "variant": r.variant, "quantity": r.quantity, "unit": unit,
                     "value_a": va, "value_b": vb, "change": change, "relative_change": rel})
    return pd.DataFrame(rows, columns=QUANTITY_COLUMNS).sort_values(KEY, kind="stable").reset_index(drop=True)


# what a tree's runs do not read: its folder, and the workflow's studies and validation (a study
# point's tree has none of its own)
NOT_COMPARED = ("results_root", "studies", "validation")


def compare_configs(tree_a, tree_b) -> pd.DataFrame:
    """The config keys (dotted paths) whose values differ between the trees' config.resolved.yaml
    (CONFIG_COLUMNS; empty when either tree has none), but for the sections of NOT_COMPARED."""
    paths = [Path(t) / "config.resolved.yaml" for t in (tree_a, tree_b)]
    if not all(p.exists() for p in paths):
        return pd.DataFrame(columns=CONFIG_COLUMNS)
    fa, fb = ({k: v for k, v in _flat(yaml.safe_load(p.read_text())).items() if k.split(".")[0] not in NOT_COMPARED}
              for p in paths)
    keys = [k for k in dict.fromkeys([*fa, *fb]) if fa.get(k) != fb.get(k)]
    return pd.DataFrame([{"key": k, "value_a": fa.get(k, ""), "value_b": fb.get(k, "")} for k in keys],
                        columns=CONFIG_COLUMNS)


def format_comparison(quantities: pd.DataFrame, configs: pd.DataFrame, tree_a, tree_b, configs_found: bool) -> str:
    """The text `endopipe compare` prints: the config keys that differ, then the quantities by run."""
    lines = [f"A = {tree_a}", f"B = {tree_b}"]
    if not configs_found:
        lines.append("config: not compared (a tree has no config.resolved.yaml)")
    elif configs.empty:
        lines.append("config: the same (results_root, studies and validation not compared)")
    else:
        lines.append(f"config keys that differ ({len(configs)}):")
        lines += [f"  {r.key}: {r.value_a!r} -> {r.value_b!r}" for r in configs.itertuples()]
    if quantities.empty:
        lines.append("quantities: none differs")
        return "\n".join(lines) + "\n"
    lines.append(f"quantities that differ ({len(quantities)}, in {quantities.groupby(KEY[:3]).ngroups} runs):")
    for (model, case, variant), group in quantities.groupby(KEY[:3], sort=False):
        for side, absent in (("A", "value_b"), ("B", "value_a")):
            if group[absent].isna().all():  # a run of one tree only: one line, not every quantity
                lines.append(f"  {model}/{case}/{variant}: only in {side} ({len(group)} quantities)")
                break
        else:
            lines.append(f"  {model}/{case}/{variant}")
            lines += [_quantity_line(r) for r in group.itertuples()]
    return "\n".join(lines) + "\n"


def _quantity_line(r) -> str:
    unit = "" if str(r.unit) in ("1", "nan") else f" {r.unit}"
    rel = f" ({r.relative_change:+.2%})" if math.isfinite(r.relative_change) else ""
    return f"    {r.quantity}: {_num(r.value_a)} -> {_num(r.value_b)}{unit}{rel}"


def _num(v: float) -> str:
    return "absent" if math.isnan(v) else f"{v:.6g}"
