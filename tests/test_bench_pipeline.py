"""The log parsing of benchmarks/bench_pipeline.py (its figures come from Snakemake's log)."""
import sys
from datetime import datetime
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_pipeline  # noqa: E402

LOG = """\
[Sun Dec 13 07:37:18 2026]
localrule topology:
    output: results/topology/suspended.json
    jobid: 3
[Sun Dec 13 07:37:18 2026]
rule solve:
    output: results/runs/suspended/tension/no_CSK/status.json
    jobid: 12
[Sun Dec 13 07:37:19 2026]
Finished jobid: 3 (Rule: topology)
1 of 3 steps (33%) done
[Sun Dec 13 07:37:20 2026]
localrule solve:
    jobid: 13
[Sun Dec 13 07:47:18 2026]
Finished jobid: 12 (Rule: solve)
[Sun Dec 13 07:57:20 2026]
Finished jobid: 13 (Rule: solve)
"""


def test_job_spans_pair_each_start_with_its_finish():
    spans = bench_pipeline.job_spans(LOG)
    assert sorted(spans) == ["solve", "topology"]
    assert [(b - a).total_seconds() for a, b in spans["topology"]] == [1.0]
    assert sorted((b - a).total_seconds() for a, b in spans["solve"]) == [600.0, 1200.0]
    # two overlapping solves: the union is from the first start to the last finish
    assert bench_pipeline.union_seconds(spans["solve"]) == 1202.0


def test_union_of_disjoint_and_nested_intervals():
    t = lambda s: datetime(2026, 12, 13, 8, 0, s)  # noqa: E731
    assert bench_pipeline.union_seconds([(t(0), t(10)), (t(2), t(5)), (t(20), t(30))]) == 20.0
    assert bench_pipeline.union_seconds([]) == 0.0
