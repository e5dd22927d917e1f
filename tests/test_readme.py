"""The README's figures are the run's: its counts follow from the config, its table of the
paper's numbers is the one `endopipe paper-table` prints from the committed validation.csv of
the whole default run (docs/default_run/), and its wall time is that run's."""
import json
import re

import pandas as pd

from endopipe.config import load_config
from endopipe.config.studies import expand_studies, main_jobs, tree_jobs
from endopipe.results.paper_table import paper_table_markdown

START, END = "<!-- paper-table: start -->\n", "<!-- paper-table: end -->"


def _readme(repo) -> str:
    return (repo / "README.md").read_text()


def test_the_readme_is_short(repo):
    assert len(_readme(repo).splitlines()) <= 200


def test_the_readme_counts_the_runs_the_default_config_makes(repo):
    cfg = load_config(repo / "config" / "config.yaml")
    points = expand_studies(cfg)
    trees = {p.root for p in points if p.root != cfg["results_root"]}
    study_runs = sum(len(tree_jobs(points, t)) for t in trees)
    assert f"({len(main_jobs(cfg))} main runs, {study_runs} study runs;" in _readme(repo)


def test_the_readme_table_is_the_default_runs_validation(repo):
    text = _readme(repo)
    block = text.split(START, 1)[1].split(END, 1)[0]
    table = pd.read_csv(repo / "docs" / "default_run" / "validation.csv", keep_default_na=False)
    assert block == paper_table_markdown(table)


def test_the_readme_wall_time_is_the_default_runs(repo):
    run = json.loads((repo / "docs" / "default_run" / "run.json").read_text())
    minutes = round(run["wall_time_s"] / 60)
    assert f"{minutes // 60} h {minutes % 60:02d} min on two cores" in _readme(repo)
    assert run["check"].startswith("endopipe") and "check passed" in run["check"]


def test_every_document_the_readme_names_exists(repo):
    for path in set(re.findall(r"`((?:docs|config|benchmarks|workflow|tests)/[^`*{}<> ]+)`", _readme(repo))):
        assert (repo / path).exists(), path
