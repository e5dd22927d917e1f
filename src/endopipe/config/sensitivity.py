"""Global sensitivity studies (a study's `sensitivity` section): sampled points and their checks.

A sensitivity study is a study whose points are not listed but sampled: SALib (Herman & Usher,
J. Open Source Softw. 2 (2017) 97; Iwanaga et al., Socio-Environ. Syst. Model. 4 (2022) 18155)
draws them in the unit cube of the parameters, each coordinate u in [0, 1] mapped to a config
value by its parameter's range and distribution:

- `uniform`:      x = lo + u (hi - lo);
- `log_uniform`:  x = lo (hi / lo)^u  (lo, hi > 0);

a `range` gives x itself, a `times` range a factor of the main config's value of each `key`
(several keys scaled together, e.g. a nucleus's G and K), and `ratio_to: <key>` makes x the
ratio of `key` to that key's value in the same point (e.g. the cytoplasm's K/G).

- `morris`: Morris elementary effects (Morris, Technometrics 33 (1991) 161; mu* of Campolongo
  et al., Environ. Model. Softw. 22 (2007) 1509): `samples` trajectories of k + 1 points on a
  grid of `levels` levels, r (k + 1) points in all.
- `sobol`: Saltelli's scheme (Saltelli et al., Comput. Phys. Commun. 181 (2010) 259) for Sobol'
  first-order and total indices, N (k + 2) points for a base sample N = `samples` (a power of 2).

The sample is fixed by `seed`: the same config gives the same points, in the same order, named
sample_0000, sample_0001, ...  Every point is an ordinary study point (endopipe.config.studies).
"""
from __future__ import annotations

import copy
import functools
import json
import math

from endopipe.config.canonical import canonical_json
from endopipe.config.targets import target_ids

METHODS = ("morris", "sobol")
DISTRIBUTIONS = ("uniform", "log_uniform")
RATIO_QUANTITY = "force_ratio_to_hybrid"  # computed by the tree's summary from the run's hybrid partner


def sensitivity_section(spec: dict) -> dict:
    """A study's `sensitivity` section with the schema's defaults filled (a study is a free-named
    entry of `studies`, whose defaults the config check does not fill)."""
    from endopipe.config.schema import _fill_defaults, load_schema

    study_schema = next(iter(load_schema()["properties"]["studies"]["patternProperties"].values()))
    return _fill_defaults(copy.deepcopy(spec["sensitivity"]), study_schema["properties"]["sensitivity"])


def parameter_keys(param: dict) -> list[str]:
    """The config keys one parameter sets (its `key`, a string or a list)."""
    key = param["key"]
    return [key] if isinstance(key, str) else list(key)


def bounds_of(param: dict) -> tuple[float, float]:
    """(lo, hi) of a parameter: its `range`, or its `times` factors."""
    lo, hi = param["range"] if "range" in param else param["times"]
    return float(lo), float(hi)


def unit_to_value(param: dict, u: float) -> float:
    """The parameter's value (or factor) at unit coordinate u (module docstring)."""
    lo, hi = bounds_of(param)
    if param.get("distribution", "uniform") == "log_uniform":
        return lo * (hi / lo) ** u
    return lo + u * (hi - lo)


def sensitivity_problems(name: str, spec: dict, setting) -> list[str]:
    """Problems of one study's `sensitivity` section; `setting(key)` is the main config's value
    of a dotted key, or None when there is no such setting."""
    where = f"studies.{name}.sensitivity"
    sens = sensitivity_section(spec)
    problems = []
    if spec.get("sweep") or spec.get("points"):
        problems.append(f"studies.{name}: sensitivity with {'sweep' if spec.get('sweep') else 'points'} -- a "
                        "sensitivity study samples its points; give its parameters under sensitivity, not a sweep "
                        "or points")
    if sens["method"] == "sobol" and (sens["samples"] & (sens["samples"] - 1)):
        problems.append(f"{where}.samples: {sens['samples']} -- Sobol' sampling needs a power of 2 as its base "
                        f"sample, e.g. {2 ** max(1, round(math.log2(sens['samples'])))}")
    if sens["method"] == "morris" and sens["levels"] % 2:
        problems.append(f"{where}.levels: {sens['levels']} -- Morris's grid needs an even number of levels "
                        "(Morris 1991), e.g. 4")
    seen: dict[str, str] = {}
    for pname, param in sens["parameters"].items():
        at = f"{where}.parameters.{pname}"
        has_range, has_times = "range" in param, "times" in param
        if has_range == has_times:
            problems.append(f"{at}: give either range: [lo, hi] (values) or times: [lo, hi] (factors of the "
                            "main config's value)")
            continue
        lo, hi = bounds_of(param)
        label = "range" if has_range else "times"
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
            problems.append(f"{at}.{label}: [{lo:g}, {hi:g}] -- needs lo < hi (both finite), e.g. [{lo:g}, "
                            f"{(abs(lo) * 2 or 1):g}]")
        elif param.get("distribution", "uniform") == "log_uniform" and lo <= 0:
            problems.append(f"{at}.{label}: [{lo:g}, {hi:g}] -- a log_uniform range must lie above 0 "
                            "(log of its bounds); give lo > 0 or distribution: uniform")
        elif has_times and lo <= 0:
            problems.append(f"{at}.times: [{lo:g}, {hi:g}] -- factors must be positive")
        for key in parameter_keys(param):
            if key in seen:
                problems.append(f"{at}.key: {key!r} -- also set by parameter {seen[key]}; a key belongs to one "
                                "parameter")
            seen.setdefault(key, pname)
            current = setting(key)
            if current is None:
                problems.append(f"{at}.key: {key!r} -- not a config setting (give a full dotted path like "
                                "materials.cytoplasm.shear_modulus_Pa)")
            elif isinstance(current, bool) or not isinstance(current, (int, float)):
                problems.append(f"{at}.key: {key!r} is {current!r} -- a sensitivity parameter must be a number "
                                "setting")
        if "ratio_to" in param:
            if has_times:
                problems.append(f"{at}: ratio_to with times -- a ratio is given as a range of the ratio itself")
            ref = setting(param["ratio_to"])
            if ref is None or isinstance(ref, bool) or not isinstance(ref, (int, float)):
                problems.append(f"{at}.ratio_to: {param['ratio_to']!r} -- not a number setting of the config")
        if isinstance(param["key"], list) and not has_times:
            problems.append(f"{at}.key: {param['key']} -- several keys take one value only as factors: give "
                            "times: [lo, hi]")
    runs = set(spec.get("runs") or [])
    for oname, out in sens["outputs"].items():
        at = f"{where}.outputs.{oname}"
        if out["run"] not in runs:
            problems.append(f"{at}.run: {out['run']!r} -- not one of the study's runs; add it to "
                            f"studies.{name}.runs")
        model, case, variant = out["run"].split("/")
        if out["quantity"] == RATIO_QUANTITY and f"{model}/{case}/hybrid" not in runs:
            problems.append(f"{at}: {RATIO_QUANTITY} of {out['run']} needs its hybrid partner: add "
                            f"{model}/{case}/hybrid to studies.{name}.runs")
        elif out["quantity"] not in summary_quantity_names(model, case):
            from difflib import get_close_matches

            near = get_close_matches(out["quantity"], sorted(summary_quantity_names(model, case)), n=2)
            problems.append(f"{at}.quantity: {out['quantity']!r} -- not a summary quantity of {model}/{case}"
                            + (f"; did you mean {', '.join(near)}?" if near else "; see docs/outputs.md"))
        if out.get("target") and out["target"] not in target_ids():
            problems.append(f"{at}.target: {out['target']!r} -- not a paper target id; the ids are in "
                            "src/endopipe/data/paper_targets.csv")
    return problems


def summary_quantity_names(model: str, case: str) -> set[str]:
    """Every quantity a run of (model, case) can write in its tree's summary.csv: those of every run
    (`endopipe.names.RUN_QUANTITIES`), the case's own declared ones and the knockout ratio."""
    from endopipe.job.cases import load_case
    from endopipe.names import RUN_QUANTITIES

    return {*RUN_QUANTITIES, *(q.name for q in load_case(model, case).quantities), RATIO_QUANTITY}


def sample_points(spec: dict, setting) -> list[tuple[str, dict, dict]]:
    """[(point name, {parameter: unit coordinate}, overrides)] of one sensitivity study, in
    sampling order; `setting(key)` is the main config's value of a key (for `times` and the
    `ratio_to` keys no parameter sets)."""
    sens = sensitivity_section(spec)
    params = sens["parameters"]
    unit = unit_sample(canonical_json(sens))
    points = []
    width = max(4, len(str(len(unit) - 1)))
    for i, row in enumerate(unit):
        coords = dict(zip(params, row))
        overrides = {}
        for pname, param in params.items():
            value = unit_to_value(param, coords[pname])
            for key in parameter_keys(param):
                overrides[key] = value * float(setting(key)) if "times" in param else value
        for pname, param in params.items():
            if "ratio_to" in param:
                ref = param["ratio_to"]
                overrides[param["key"]] = unit_to_value(param, coords[pname]) * float(
                    overrides[ref] if ref in overrides else setting(ref))
        points.append((f"sample_{i:0{width}d}", coords, overrides))
    return points


def salib_problem(names) -> dict:
    """The SALib problem of the unit cube: every parameter on [0, 1] (mapped by `unit_to_value`)."""
    names = list(names)
    return {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}


@functools.lru_cache(maxsize=32)
def unit_sample(sensitivity_json: str) -> tuple:
    """The sample in the unit cube, rows of coordinates in `parameters` order (cached by the
    section's canonical JSON: the Snakefile and every job draw it once per process)."""
    sens = json.loads(sensitivity_json)  # canonical JSON: every number a float
    problem = salib_problem(sens["parameters"])
    if sens["method"] == "morris":
        from SALib.sample import morris

        x = morris.sample(problem, int(sens["samples"]), num_levels=int(sens["levels"]), seed=int(sens["seed"]))
    else:
        from SALib.sample import sobol

        x = sobol.sample(problem, int(sens["samples"]), calc_second_order=False, scramble=True, seed=int(sens["seed"]))
    return tuple(tuple(float(v) for v in row) for row in x)
