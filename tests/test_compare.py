"""`endopipe compare TREE_A TREE_B`: every quantity that differs between two trees, per run, with
its relative change, the runs and quantities one tree lacks, and the config keys that differ."""
import pandas as pd
import pytest
import yaml

from endopipe.cli import main
from endopipe.config import dump_config, validate_config


def _tree(path, values: dict, prestrain: float):
    path.mkdir(parents=True)
    rows = [{"model": m, "case": c, "variant": v, "quantity": q, "value": x, "unit": u}
            for (m, c, v, q, u), x in values.items()]
    pd.DataFrame(rows).to_csv(path / "summary.csv", index=False)
    cfg = validate_config({"results_root": path.name, "materials": {"actin_filament": {"prestrain": prestrain}}})
    (path / "config.resolved.yaml").write_text(dump_config(cfg))
    return path


FORCE = ("suspended", "tension", "hybrid", "reaction_force_at_max", "pN")
STRAIN = ("suspended", "tension", "hybrid", "nucleus_max_eps1", "1")
NO_AF = ("suspended", "tension", "no_AF", "reaction_force_at_max", "pN")


def test_compare_lists_what_differs_with_relative_changes_and_config_keys(tmp_path, capsys):
    a = _tree(tmp_path / "base", {FORCE: 1000.0, STRAIN: 0.2, NO_AF: 700.0}, -0.24)
    b = _tree(tmp_path / "variant", {FORCE: 1100.0, STRAIN: 0.2 * (1 + 1e-12), NO_AF: 700.0,
                                     ("flat", "shear", "hybrid", "shear_force_pN", "pN"): 5.0}, -0.12)
    out, out_config = tmp_path / "q.csv", tmp_path / "c.csv"
    assert main(["compare", str(a), str(b), "--out-csv", str(out), "--out-config-csv", str(out_config)]) == 0
    text = capsys.readouterr().out
    table = pd.read_csv(out)
    # the force changed by +10%, the strain only by round-off, no_AF not at all; flat shear is B's only
    assert table[["model", "case", "variant", "quantity"]].values.tolist() == [
        ["flat", "shear", "hybrid", "shear_force_pN"], ["suspended", "tension", "hybrid", "reaction_force_at_max"]]
    force = table.iloc[1]
    assert force["value_a"] == 1000.0 and force["value_b"] == 1100.0
    assert force["relative_change"] == pytest.approx(0.1)
    assert pd.isna(table.iloc[0]["value_a"])
    configs = pd.read_csv(out_config)
    assert configs.values.tolist() == [["materials.actin_filament.prestrain", -0.24, -0.12]]
    assert "materials.actin_filament.prestrain: -0.24 -> -0.12" in text
    assert "reaction_force_at_max: 1000 -> 1100 pN (+10.00%)" in text and "flat/shear/hybrid: only in B (1 quantities)" in text
    # a tighter rtol than the round-off lists the strain too
    main(["compare", str(a), str(b), "--rtol", "0", "--out-csv", str(out)])
    assert "nucleus_max_eps1" in set(pd.read_csv(out)["quantity"])


def test_compare_of_a_folder_without_summary_names_it_and_the_fix(tmp_path, capsys):
    a = _tree(tmp_path / "base", {FORCE: 1.0}, -0.24)
    assert main(["compare", str(a), str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err
    assert "nothing: no summary.csv" in err and "snakemake -j2" in err
