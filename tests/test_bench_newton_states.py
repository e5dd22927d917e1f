"""The branch counting of benchmarks/bench_newton_states.py (its figures are measurements)."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_newton_states  # noqa: E402
from endopipe.fem.elements.truss import TrussElementSet  # noqa: E402
from test_membrane import SLACK, TAUT, WRINKLED, _mesh, deformed, make_set  # noqa: E402


def test_every_point_that_changes_branch_is_counted_once_per_evaluation():
    """A tri6 sheet taut, then wrinkled, then wrinkled again, then slack: every point switches
    at the second and fourth evaluations, none at the third.  A truss beside it, stretched then
    shortened, goes slack once; the counter's own stop comes after --max-evaluations."""
    x, conn = _mesh("tri6")
    sheet, _ = make_set(x, conn, wrinkling=True)
    truss = TrussElementSet("AF", np.array([[0, 2]]), x, np.array([[0, 1, 2, 6, 7, 8]]), 100.0, 0.0)  # along x
    points = sheet.dN_dS.shape[0] * sheet.dN_dS.shape[1]
    counter = bench_newton_states.BranchCounter(max_evaluations=4)
    for Fh, stop in ((TAUT, False), (WRINKLED, False), (WRINKLED, False), (SLACK, True)):
        if stop:
            with pytest.raises(bench_newton_states._StopRun):
                counter.record([sheet, truss], deformed(x, Fh), {})
        else:
            counter.record([sheet, truss], deformed(x, Fh), {})
    rows = counter.rows
    assert [r["cm_switched"] for r in rows] == [0, points, 0, points]
    assert [r["cm_wrinkled"] for r in rows] == [0, points, points, 0]
    assert [r["cm_slack"] for r in rows] == [0, 0, 0, points]
    assert [r["AF_slack"] for r in rows] == [0, 0, 0, 1]  # x stretched by TAUT and WRINKLED, shortened by SLACK
    assert [r["AF_switched"] for r in rows] == [0, 0, 0, 1]
