"""The monolayer overlay's figures in the README and docs/monolayer.md are the run's: the tables
benchmarks/record_monolayer_run.py copied to docs/monolayer_run/."""
from __future__ import annotations

import json
import re

import pandas as pd
import pytest

RUN = "docs/monolayer_run"


@pytest.fixture
def record(repo):
    return json.loads((repo / RUN / "run.json").read_text())


def _duration(seconds: float) -> str:
    minutes = round(seconds / 60)
    return f"{minutes // 60} h {minutes % 60} min" if minutes >= 60 else f"{minutes} min"


def test_the_wall_time_and_run_counts_quoted_are_the_runs(repo, record):
    readme = (repo / "README.md").read_text()
    doc = (repo / "docs" / "monolayer.md").read_text()
    wall = f"{_duration(record['wall_time_s'])} on two cores"
    assert wall in readme and wall in doc
    runs = f"{record['main_runs']} main runs and {record['study_runs']} study runs"
    assert runs in readme and runs in doc
    status = pd.read_csv(repo / RUN / "run_status.csv")
    assert len(status) == record["main_runs"] + record["study_runs"]
    assert (status["status"] != "converged").sum() == record["main_runs_failed"] + record["study_runs_failed"]


def test_the_findings_quoted_are_the_runs(repo):
    doc = (repo / "docs" / "monolayer.md").read_text()
    rows = pd.read_csv(repo / RUN / "validation.csv").set_index("id")
    isolated = float(rows.at["monolayer_isolated_cell_against_centre_cell", "ours"])
    assert f"{isolated:+.0%}" in doc
    for variant in ("hybrid", "no_CSK"):
        ratio = float(rows.at[f"monolayer_vertex_traction_{variant}", "ours"])
        assert f"{ratio:.3g}" in doc
    elongation = float(rows.at["monolayer_elongation_not_pronounced", "ours"])
    assert f"{elongation:.1%}" in doc


def test_the_pictures_shown_are_the_runs(repo):
    """Every picture docs/monolayer.md shows from the record is there, as the record script copied
    it from the run's report (a PNG of that name, not a hand-made file elsewhere)."""
    doc = (repo / "docs" / "monolayer.md").read_text()
    shown = re.findall(r"\]\((monolayer_run/[^)]+\.png)\)", doc)
    assert shown, "docs/monolayer.md shows no picture of the recorded run"
    for name in shown:
        picture = repo / "docs" / name
        assert picture.name.startswith("monolayer_"), name
        assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
