"""The report's force curves show what they say: a curve lying on another is named (not hidden
under it), a case without knockouts is not titled "every knockout", and the paper's numbers of
the case are drawn on it (end force, knockout ratios).  On synthetic run folders."""
import numpy as np
import pandas as pd

from endopipe.results.report_figures import _paper_marks, curves_figure


def _run(root, model, case, variant, scale):
    d = root / "runs" / model / case / variant
    d.mkdir(parents=True)
    x = np.linspace(0.0, 0.5, 11)
    pd.DataFrame({"step": "stretch" if case == "tension" else case, "deformation_1": x,
                  "force_pN": scale * (1e4 * x + 2e4 * x**2)}).to_csv(d / "curve.csv", index=False)


def test_overlapping_curves_are_named_and_the_papers_numbers_drawn(tmp_path):
    for variant, scale in (("hybrid", 1.0), ("no_AF", 0.7), ("no_MT", 1.0 + 1e-5), ("no_IF", 1.0), ("no_CSK", 0.7)):
        _run(tmp_path, "suspended", "tension", variant, scale)
    out = tmp_path / "curve.png"
    notes = curves_figure(tmp_path, "suspended", "tension", ["hybrid", "no_AF", "no_MT", "no_IF", "no_CSK"], [], out, 7.4)
    assert out.stat().st_size > 0
    assert "no_MT lies on hybrid (within 0.1% of the force range)" in notes
    assert "no_IF lies on hybrid (within 0.1% of the force range)" in notes
    assert "no_CSK lies on no_AF (within 0.1% of the force range)" in notes
    assert not any(n.startswith("no_AF lies") for n in notes)  # 30% below the hybrid: its own curve
    forces, ratios = _paper_marks("suspended", "tension")
    assert [t["id"] for t in forces] == ["tens_force_max"]
    assert {t["variant"] for t in ratios} == {"no_CSK", "no_AF"}


def test_the_flat_shear_curve_carries_the_papers_force(tmp_path):
    _run(tmp_path, "flat", "shear", "hybrid", 1.0)
    assert curves_figure(tmp_path, "flat", "shear", ["hybrid"], [], tmp_path / "c.png", 12.5) == []
    forces, ratios = _paper_marks("flat", "shear")
    assert [(t["id"], float(t["value"])) for t in forces] == [("shear_force_flat", 759.0)] and ratios == []
