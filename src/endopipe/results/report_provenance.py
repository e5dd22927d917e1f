"""The report's last section, "Provenance": the endopipe version, git commit and machine, the
versions of the main packages, every run's status and wall time, and the resolved config."""
from __future__ import annotations

import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path

import pandas as pd

from endopipe import __version__
from endopipe.config import dump_config
from endopipe.results.html_parts import escape_html, table_html

PACKAGES = ("numpy", "scipy", "gmsh", "meshio", "pandas", "matplotlib", "snakemake", "pypardiso", "mkl", "jsonschema")
RUN_COLUMNS = ["model", "case", "variant", "status", "wall_time_s", "newton_iterations", "n_dofs"]


def provenance_section(cfg: dict, status: pd.DataFrame) -> str:
    """What made the report: versions, commit, machine, the runs' wall times, the resolved config."""
    rows = pd.DataFrame([("endopipe", __version__), ("git commit", _git_commit()), ("machine", _machine()),
                         *_package_versions()], columns=["item", "value"])
    total = pd.to_numeric(status.get("wall_time_s"), errors="coerce").sum()
    runs = status.reindex(columns=RUN_COLUMNS)
    return (f"<h2 id='provenance'>Provenance</h2>{table_html(rows)}"
            f"<h3>Runs</h3><p>{len(status)} runs, {total:.0f} s of solver wall time in all.</p>{table_html(runs)}"
            "<details><summary>The resolved config of this report</summary>"
            f"<pre>{escape_html(dump_config(cfg))}</pre></details>")


def _package_versions() -> list[tuple[str, str]]:
    versions = []
    for p in PACKAGES:
        try:
            versions.append((p, importlib.metadata.version(p)))
        except importlib.metadata.PackageNotFoundError:
            pass
    return versions


def _git_commit() -> str:
    """The commit of the installed endopipe source, marked when it has local changes."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10,
                                cwd=here).stdout.strip() or "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, timeout=10, cwd=here).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "unknown (not a git checkout)", ""
    return commit + (" (with local changes)" if dirty else "")


def _machine() -> str:
    return f"{platform.platform()}, Python {platform.python_version()}, {os.cpu_count()} CPUs"
