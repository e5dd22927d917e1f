"""The Morris screening's figures in the README and docs/sensitivity.md are the run's: the tables
benchmarks/record_sensitivity_run.py copied to docs/sensitivity_run/morris_screening/."""
from __future__ import annotations

import json
import re

import pandas as pd
import pytest

from endopipe.results.sensitivity import dominant_parameters

RUN = "docs/sensitivity_run/morris_screening"
LABELS = {"membrane G": "membrane_g", "membrane thickness": "membrane_thickness", "cytoplasm G": "cytoplasm_g",
          "cytoplasm K/G": "cytoplasm_k_over_g", "nucleus G": "nucleus_g", "AF prestrain": "af_prestrain",
          "IF waviness": "if_waviness", "FA latitude": "fa_latitude", "MT turn fraction": "mt_turn_fraction"}


@pytest.fixture
def run(repo):
    folder = repo / RUN
    read = dict(keep_default_na=False, na_values=[""])
    return (json.loads((folder / "run.json").read_text()), pd.read_csv(folder / "sensitivity_indices.csv", **read),
            pd.read_csv(folder / "sensitivity_ranges.csv", **read))


def _table_rows(text: str) -> list[list[str]]:
    """The rows of the markdown table under 'Dominant parameters' (header and rule dropped)."""
    block = text.split("**Dominant parameters**", 1)[1]
    lines = [line for line in block.splitlines() if line.startswith("|")]
    return [[c.strip() for c in line.strip("|").split("|")] for line in lines[2:]]


def test_the_wall_time_and_failures_quoted_are_the_runs(repo, run):
    record, _, _ = run
    minutes = round(record["wall_time_s"] / 60)
    wall = f"{minutes // 60} h {minutes % 60} min on two cores"
    doc = (repo / "docs" / "sensitivity.md").read_text()
    assert wall in doc and wall in (repo / "README.md").read_text()
    assert f"{record['sample_runs_failed']} of the {record['sample_runs']} runs failed" in doc
    steps = record["sample_runs_failed_by_step"]
    assert f"{steps['prestress']} in the prestress, {steps['bond']} in the pipettes' bond" in doc
    assert "check passed" in record["check"]


def test_the_table_of_dominant_parameters_and_ranges_is_the_runs(repo, run):
    _, indices, ranges = run
    rows = _table_rows((repo / "docs" / "sensitivity.md").read_text())
    assert len(rows) == len(ranges)
    for row, r in zip(rows, ranges.itertuples()):
        named = [LABELS[m.group(1).strip()] for m in re.finditer(r"([A-Za-z/ ]+?) \(", row[1])]
        assert named == [p for p, _ in dominant_parameters(indices, r.output)], (row, r.output)
        assert row[4] == r.reaches_paper_value, (row, r.output)


def test_the_knockout_ratios_quoted_are_the_runs(repo, run):
    _, _, ranges = run
    by = ranges.set_index("output")
    readme = (repo / "README.md").read_text()
    assert f"(lowest {by.at['tension_no_csk', 'min']:.2f})" in readme
    assert f"one reaches {by.at['compression_no_csk', 'min']:.2f} (paper 0.68)" in readme
    assert by.at["tension_no_csk", "reaches_paper_value"] == "no"


def test_the_sobol_worked_example_quoted_is_the_runs(repo):
    doc = (repo / "docs" / "sensitivity.md").read_text()
    forces, strains = (json.loads((repo / "docs" / "sensitivity_run" / s / "run.json").read_text())
                       for s in ("sobol_forces", "sobol_strains"))
    assert forces["wall_time_s"] == strains["wall_time_s"]  # one run of the overlay
    assert f"in {round(forces['wall_time_s'] / 60)} min ({forces['wall_time_s']:,.0f} s)" in doc
    assert f"{forces['sample_runs_failed']} of the {forces['sample_runs']} `sobol_forces` runs failed" in doc
    assert f"{strains['sample_runs_failed']} of the {strains['sample_runs']} `sobol_strains` runs" in doc
    ranges = pd.read_csv(repo / "docs" / "sensitivity_run" / "sobol_forces" / "sensitivity_ranges.csv")
    by = ranges.set_index("output")
    assert f"reaches {by.at['compression_no_csk', 'min']:.2f} (paper 0.68)" in doc
    assert f"within {by.at['tension_no_csk', 'min']:.2f}-{by.at['tension_no_csk', 'max']:.2f}" in doc
