"""The top of the report: the paper cited, the config and its mesh density, the pipeline's
verdict (failed runs and required checks first), the paper's numbers counted apart from our
checks, and the paper's numbers in a compact table with a short reason for each verdict."""
from __future__ import annotations

import numpy as np
import pandas as pd

from endopipe import __version__
from endopipe.results.html_parts import escape_html, format_cell, table_html
from endopipe.results.report_differences import short_reasons
from endopipe.results.study_runs import run_name, study_counts, study_sentence
from endopipe.results.validation import AGREES, NOT_COMPUTED, PAPER_KINDS, mesh_density, split_sentences, verdict_split

# The reproduced paper (its citation as published; the text this project works from opens with
# the article type and the title only).
PAPER = {"title": "Finite Element Simulations of Mechanical Behaviour of Endothelial Cells",
         "type": "Research Article", "authors": "Jakka V. V. S. V., Bursa J.",
         "journal": "BioMed Research International", "year": "2021", "article": "8847372",
         "doi": "10.1155/2021/8847372"}
CITATION_TEXT = (f"{PAPER['authors']} {PAPER['title']}. {PAPER['journal']} {PAPER['year']}, article "
                 f"{PAPER['article']}. doi:{PAPER['doi']}")


def headline_section(cfg: dict, validation: pd.DataFrame, status: pd.DataFrame, config_name: str | None,
                     study_status: pd.DataFrame | None = None, summary: pd.DataFrame | None = None) -> str:
    """The top of the report, down to the table of the paper's numbers.  `study_status`: the
    study runs (endopipe.results.study_runs.study_run_status), counted apart from the main runs."""
    mesh_text, expected = mesh_density(cfg)
    split = verdict_split(validation, status, list(cfg["validation"]["required"]))
    runs, paper_line, checks_line, required_line = split_sentences(split)
    return (_citation()
            + _config_box(config_name, mesh_text, expected)
            + _verdict_box(cfg, validation, status, runs, required_line, study_status)
            + f"<p class='counts'><b>{escape_html(paper_line)}</b> {escape_html(checks_line)}</p>"
            + _paper_numbers(cfg, validation, expected, split["checks"]["total"], summary))


def about_note() -> str:
    """The line saying what the report is about, below the headline."""
    return (f"<p class='note'>endopipe {__version__}: finite-element bendotensegrity models of endothelial cells, "
            "every load case and knockout of the reproduced paper. Units: um, pN, Pa; strains are logarithmic "
            "principal strains unless named otherwise.</p>")


def _citation() -> str:
    return (f"<p class='cite'>Reproduces: {escape_html(PAPER['authors'])} <i>{escape_html(PAPER['title'])}</i> "
            f"({escape_html(PAPER['type'])}). {escape_html(PAPER['journal'])} {escape_html(PAPER['year'])}, article "
            f"{escape_html(PAPER['article'])}, <a href='https://doi.org/{escape_html(PAPER['doi'])}'>"
            f"doi:{escape_html(PAPER['doi'])}</a>.</p>")


def _config_box(config_name: str | None, mesh_text: str, expected: bool) -> str:
    return (f"<div class='{'meta' if expected else 'warn'}'><b>Config:</b> "
            f"<code>{escape_html(config_name or 'not recorded')}</code><br><b>Mesh:</b> "
            f"{escape_html(mesh_text.removeprefix('Mesh: '))}</div>")


def _verdict_box(cfg: dict, validation: pd.DataFrame, status: pd.DataFrame, runs: str, required_line: str,
                 study_status: pd.DataFrame | None = None) -> str:
    """Failed runs (main, and study runs not documented to fail) and required checks that do not
    agree, or that the pipeline ran cleanly; then the study runs documented to fail, named."""
    failed = status[status.status != "converged"]
    by_id = dict(zip(validation["id"], validation["verdict"]))
    req_bad = [rid for rid in cfg["validation"]["required"] if by_id.get(rid) != AGREES]
    counts = study_counts(study_status) if study_status is not None else None
    runs += f" {study_sentence(counts)}" if counts else ""
    expected = "" if counts is None or counts["expected"].empty else (
        "<div class='meta'><b>Study runs documented to fail</b> (<code>validation.expected_failures</code>):<ul>"
        + "".join(f"<li>{escape_html(run_name(r))} (points {escape_html(r.points)}): failed at step "
                  f"{escape_html(r.step)}, load fraction {_fraction(r.load_fraction)}; expected: "
                  f"{escape_html(r.expected_reason)}</li>" for r in counts["expected"].itertuples())
        + "</ul></div>")
    stale = "" if counts is None or counts["stale"].empty else (
        "<p class='note'>Listed as expected to fail but converged: "
        + ", ".join(escape_html(run_name(r)) for r in counts["stale"].itertuples())
        + " (<code>validation.expected_failures</code> is stale there).</p>")
    unexpected = [] if counts is None else list(counts["unexpected"].itertuples())
    if not len(failed) and not req_bad and not unexpected:
        return (f"<div class='ok'><b>The pipeline ran cleanly:</b> {escape_html(runs)} {escape_html(required_line)} "
                "That is not the same as reproducing the paper: see its numbers below.</div>" + expected + stale)
    lines = [f"<li>run <b>{escape_html(r.model)}/{escape_html(r.case)}/{escape_html(r.variant)}</b> FAILED at step "
             f"{escape_html(r.step)}, load fraction {escape_html(r.load_fraction)}: {escape_html(r.message)}</li>"
             for r in failed.itertuples()]
    lines += [f"<li>study run <b>{escape_html(run_name(r))}</b> (points {escape_html(r.points)}) FAILED, not documented "
              f"to: step {escape_html(r.step)}, load fraction {_fraction(r.load_fraction)}: "
              f"{escape_html(r.message or r.status)}</li>" for r in unexpected]
    lines += [f"<li>required check <b>{escape_html(rid)}</b>: {escape_html(by_id.get(rid, 'no such row'))}</li>"
              for rid in req_bad]
    return (f"<div class='fail'><b>This pipeline run did not pass.</b> {escape_html(runs)} "
            f"{escape_html(required_line)}<ul>{''.join(lines)}</ul></div>" + expected + stale)


def _fraction(value) -> str:
    """A load fraction as 4 significant digits ('' when there is none)."""
    number = pd.to_numeric(pd.Series([value]), errors="coerce").iloc[0]
    return f"{number:.4g}" if np.isfinite(number) else escape_html(value)


def _paper_numbers(cfg: dict, validation: pd.DataFrame, expected: bool, n_checks: int,
                   summary: pd.DataFrame | None = None) -> str:
    """The section "The paper's numbers": one row per number, paper beside ours, verdict and why."""
    paper = validation[validation["kind"].isin(PAPER_KINDS)]
    reasons = short_reasons(cfg, validation, summary)
    rows = [_paper_number_row(r, reasons, expected) for _, r in paper.iterrows()]
    compact = pd.DataFrame(rows, columns=["quantity", "paper", "ours", "verdict", "why"])
    return ("<h2 id='paper-numbers'>The paper's numbers</h2>"
            + ("" if expected else "<p>On this mesh the paper's numbers are not expected to agree; a difference "
                                   "here is not a finding about the models.</p>")
            + "<div class='scroll'>" + table_html(compact, row_class=lambda r: str(r["verdict"]).replace(" ", ""))
            + "</div><p class='note'>Longer explanations: <a href='#differences'>where we differ, and why</a>. "
            f"The internal checks ({n_checks} rows: curve stiffening, the paper's statements "
            "without a number, consistency) and every column: <a href='#validation'>the full table</a>. Two "
            "published claims tested beyond the paper: <a href='#biaxial'>biaxial stretch</a>.</p>")


def _paper_number_row(r, reasons: dict, expected: bool) -> dict:
    unit = "" if str(r["unit"]) in ("1", "") else f" {r['unit']}"
    if str(r["paper_value"]):
        value = str(r["paper_value"]) + (f" +/- {r['paper_plus_minus']}" if str(r["paper_plus_minus"]) else "") + unit
    else:
        value = f"\"{str(r['note']).split(';')[0].strip(chr(34))}\" (no number)"
    where = "" if r["model"] == "all" else f" ({r['model']}/{r['case']}/{r['variant']})"
    ours = pd.to_numeric(pd.Series([r["ours"]]), errors="coerce").iloc[0]
    return {"quantity": f"{r['id']}: {r['quantity']}{where}", "paper": value,
            "ours": (format_cell(float(ours)) + unit) if np.isfinite(ours) else "",
            "verdict": r["verdict"], "why": _why(r, reasons, expected)}


def _why(row, reasons: dict, expected: bool) -> str:
    """Short reason of one validation row's verdict, from `short_reasons` or the row's note."""
    note = str(row["note"])
    if "not compared:" in note:
        return "not compared:" + note.split("not compared:", 1)[1]
    if row["verdict"] == NOT_COMPUTED:
        if "ours: " in note:
            return note.split("ours: ", 1)[1]
        return "the run is not in this config, or it failed"
    if row["verdict"] == AGREES:
        rule = str(row["tolerance_rule"]).split(":")[0].split(" (")[0].strip()
        return f"within {rule}" if rule else ""
    if row["id"] in reasons:
        return reasons[row["id"]]
    return "not isolated yet" if expected else "coarse check mesh: agreement not expected"
