"""The paper's numbers beside ours as a Markdown table, from a validation.csv: the table the README
shows (`endopipe paper-table`), so that none of its figures is typed by hand.

One row per row of the paper's numbers (validation kinds "paper target" and "derived from the
paper"): its id and quantity, the paper's value, ours (4 significant digits) and the verdict,
then one line counting the verdicts and the other rows (internal checks, published claims).
"""
from __future__ import annotations

import math

import pandas as pd

from endopipe.results.validation import AGREES, CLAIM_KIND, DIFFERS, NOT_COMPUTED, PAPER_KINDS


def _value(text, unit: str) -> str:
    number = pd.to_numeric(pd.Series([text]), errors="coerce").iloc[0]
    if not math.isfinite(number):
        return ""
    shown = f"{float(f'{number:.4g}'):.6g}"  # 4 significant digits, no exponent below 1e6
    return shown + ("" if unit in ("1", "") else f" {unit}")


def paper_table_markdown(validation: pd.DataFrame) -> str:
    """The Markdown table of the paper's numbers and the line that counts the verdicts."""
    paper = validation[validation["kind"].isin(PAPER_KINDS)]
    lines = ["| id | quantity | paper | ours | verdict |", "|---|---|---|---|---|"]
    for r in paper.itertuples():
        unit = str(r.unit)
        where = "" if r.model == "all" else f" ({r.model}/{r.case}/{r.variant})"
        shown = (_value(r.paper_value, unit) + (f" +/- {r.paper_plus_minus}" if str(r.paper_plus_minus) else "")
                 if str(r.paper_value) else "(statement)")
        lines.append(f"| {r.id} | {r.quantity}{where} | {shown} | {_value(r.ours, unit)} | {r.verdict} |")
    verdicts = paper["verdict"].tolist()
    others = validation[~validation["kind"].isin(PAPER_KINDS)]
    checks = others[others["kind"] != CLAIM_KIND]
    claims = others[others["kind"] == CLAIM_KIND]
    lines.append("")
    lines.append(f"{len(paper)} rows of the paper's numbers: {verdicts.count(AGREES)} agree, {verdicts.count(DIFFERS)} "
                 f"differ, {verdicts.count(NOT_COMPUTED)} not computed; beside them {len(checks)} internal checks "
                 f"({(checks['verdict'] == AGREES).sum()} pass) and {len(claims)} published claims tested beyond "
                 f"the paper ({(claims['verdict'] == AGREES).sum()} hold), {len(validation)} rows in all.")
    return "\n".join(lines) + "\n"
