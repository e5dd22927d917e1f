"""Tables over all models of what the "frame" builds: mesh quality and cytoskeleton counts.

One row per model.  The JSON files' keys belong to the mesher and the topology generator;
this module only flattens their scalar entries (nested dicts become `outer.inner` columns,
lists are left out) so new keys appear in the tables without a change here.
"""
from __future__ import annotations

import json
from pathlib import Path

from endopipe.atomic import write_csv


SCALARS = (str, int, float, bool, type(None))


class SummaryInputError(ValueError):
    """An input JSON file that is missing or malformed."""


def flatten_scalars(data: dict, prefix: str = "") -> dict:
    """{'a': 1, 'b': {'c': 2}, 'l': [..]} -> {'a': 1, 'b.c': 2} (lists dropped)."""
    out = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten_scalars(value, name + "."))
        elif isinstance(value, SCALARS):
            out[name] = value
    return out


def _read(path) -> dict:
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SummaryInputError(f"{path}: cannot be read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise SummaryInputError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise SummaryInputError(f"{path}: expected a JSON object at the top level")
    return data


def _model(data: dict, path, suffix: str = "") -> str:
    if isinstance(data.get("model"), str):
        return data["model"]
    stem = Path(path).stem
    return stem[: -len(suffix)] if suffix and stem.endswith(suffix) else stem


def quality_rows(paths) -> list[dict]:
    """One row per quality JSON: model, then its flattened scalar entries."""
    rows = []
    for path in paths:
        data = _read(path)
        row = {"model": _model(data, path, "_quality")}
        row.update({k: v for k, v in flatten_scalars(data).items() if k != "model"})
        rows.append(row)
    return rows


def counts_rows(paths) -> list[dict]:
    """One row per topology JSON: our counts, the paper's (`paper_<name>`) and their difference."""
    rows = []
    for path in paths:
        data = _read(path)
        ours = flatten_scalars(data.get("counts") or {})
        paper = flatten_scalars(data.get("paper_counts") or {})
        row = {"model": _model(data, path)}
        row.update(ours)
        row.update({f"paper_{k}": v for k, v in paper.items()})
        for k, v in ours.items():
            p = paper.get(k)
            if _is_number(v) and _is_number(p):
                row[f"{k}_minus_paper"] = v - p
        rows.append(row)
    return rows


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def write_table(rows: list[dict], path) -> None:
    """CSV with the union of the rows' columns, in first-seen order."""
    import pandas as pd

    columns = []
    for row in rows:
        columns += [k for k in row if k not in columns]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    write_csv(path, pd.DataFrame(rows, columns=columns))


def collect_frame(quality_paths, topology_paths, out_quality_csv, out_counts_csv) -> None:
    """Write the quality and counts tables (one row per model)."""
    write_table(quality_rows(quality_paths), out_quality_csv)
    write_table(counts_rows(topology_paths), out_counts_csv)
