"""Parameter studies (config key `studies`): named override sets, one-key sweeps, named points and
sampled points (a `sensitivity` section: endopipe.config.sensitivity).

A study reruns chosen (model, case, variant) jobs with its `overrides` applied to the main
config and, with a `sweep`, once per value of one config key, or, with `points`, once per named
set of overrides (several keys at once; a point's keys win over the study's `overrides`). Each
value or named set is a *point* with its own resolved config and its own results tree
`results/studies/{study}/{point}/` (config, runs, summary.csv), built by the same workflow
rules as `results/`; its meshes and topology too, unless an earlier tree (the main one first)
has the same geometry, topology and mesh sections, whose frame its runs then read
(`FRAME_TREE` in workflow/rules/common.smk).  No job runs twice: a point whose config is the main config
and whose runs are all main runs (e.g. the default-size point of a mesh-convergence study)
reads the main tree `results/`, and points of different studies with the same config share the
tree of the first of them, which runs the union of their jobs; each point takes only its own
runs from its tree.  A point's config is validated like the main one, so a sweep value out of
range stops the run before any job, naming the study, the value (or the point and its key) and
the bound.
"""
from __future__ import annotations

import copy
import difflib
import functools
import math
import re
from dataclasses import dataclass

from endopipe.config.canonical import canonical_json
from endopipe.config.layers import apply_overrides
from endopipe.config.schema import ConfigError, _show, check_config, load_schema
from endopipe.config.sensitivity import parameter_keys, sample_points, sensitivity_problems
from endopipe.job.cases import cases_by_model, run_inputs

MAIN_ROOT = "results"  # the default of `results_root`: the main tree of a config
NOT_OVERRIDABLE = ("studies", "validation", "results_root")


@dataclass(frozen=True)
class StudyPoint:
    """One point of one study: its folder, swept value (a `points` study: the point's name),
    resolved config and jobs."""

    study: str
    name: str
    value: object
    config: dict
    runs: tuple  # ((model, case, variant), ...), dependencies included
    shared_root: str = ""  # the tree of an identical config (the main tree or an earlier point's), if any
    results_root: str = MAIN_ROOT  # the config's `results_root`

    @property
    def folder(self) -> str:
        return f"{self.results_root}/studies/{self.study}/{self.name}"

    @property
    def root(self) -> str:
        """The results tree the point's runs live in."""
        return self.shared_root or self.folder


def config_leaf_paths() -> set[str]:
    """Dotted paths of every setting of the schema (leaves under `properties`)."""
    return set(_leaf_types())


@functools.lru_cache(maxsize=1)
def _leaf_types() -> dict:
    """{dotted path of every setting: its schema types}."""
    out: dict[str, frozenset] = {}

    def walk(schema, prefix):
        props = schema.get("properties")
        if props and schema.get("type") == "object":
            for key, sub in props.items():
                walk(sub, f"{prefix}.{key}" if prefix else key)
        elif prefix:
            t = schema.get("type", ())
            out[prefix] = frozenset([t] if isinstance(t, str) else t)

    walk(load_schema(), "")
    return out


def point_name(key: str, value) -> str:
    """Folder name of a sweep point: '<last key part>_<value>', e.g. 'prestrain_-0.24'.

    Numbers are named by value: a number setting's value as a float ('shear_modulus_Pa_170.0'
    for 170 and 170.0), an integer setting's whole value as an integer ('n_increments_10')."""
    types = _leaf_types().get(key, frozenset())
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
        if "integer" in types and "number" not in types and float(value).is_integer():
            value = int(value)
        elif "number" in types:
            value = float(value)
    text = value if isinstance(value, str) else (repr(value) if isinstance(value, float) else str(value))
    text = re.sub(r"[^A-Za-z0-9.+-]+", "_", text).strip("_") or "empty"
    return f"{key.rsplit('.', 1)[-1]}_{text}"


def parse_run(text: str) -> tuple[str, str, str]:
    model, case, variant = text.split("/")
    return model, case, variant


def with_reference_runs(jobs) -> tuple:
    """The (model, case, variant) jobs plus the runs they read (`endopipe.job.cases.run_inputs`:
    dome/shear reads the flat/shear/hybrid run whose force it applies)."""
    jobs = list(jobs)
    for model, case, _variant in list(jobs):
        for need in run_inputs(model, case):
            if tuple(need.run) not in jobs:
                jobs.append(tuple(need.run))
    return tuple(jobs)


def main_jobs(cfg: dict) -> tuple:
    """(model, case, variant) of every job of the main tree: the enabled cases of the config."""
    jobs = []
    for model in cfg["models"]:
        for case in cases_by_model()[model]:
            spec = cfg["cases"][model][case]
            if spec["enabled"]:
                jobs += [(model, case, variant) for variant in spec["variants"]]
    return with_reference_runs(jobs)


_CHECKED: dict[str, dict] = {}  # canonical JSON of (main config, point overrides) -> its checked config


def checked_point_config(cfg: dict, overrides: dict) -> dict:
    """`check_config` of the main config (studies emptied) with a point's `overrides`, computed once
    per process: the study checks and the expansion both need every point's, and a sensitivity
    study has thousands (each check about 30 ms).  Raises ConfigError as check_config does."""
    key = canonical_json({"config": {k: v for k, v in cfg.items() if k != "studies"}, "overrides": overrides})
    if key not in _CHECKED:
        if len(_CHECKED) > 20000:
            _CHECKED.clear()
        try:
            _CHECKED[key] = check_config(apply_overrides(_base_config(cfg), overrides))
        except ConfigError as exc:
            _CHECKED[key] = exc
    found = _CHECKED[key]
    if isinstance(found, ConfigError):
        raise found
    return copy.deepcopy(found)


def _base_config(cfg: dict) -> dict:
    base = copy.deepcopy(cfg)
    base["studies"] = {}
    return base


def _point_overrides(spec: dict, base: dict) -> list[tuple[str, object, dict]]:
    """[(point name, swept value, overrides)] of one study spec; a named point's value is its name,
    a sensitivity sample's too (its values drawn by `endopipe.config.sensitivity`, whose `times`
    and `ratio_to` read `base` with the study's overrides)."""
    overrides = dict(spec.get("overrides") or {})
    if spec.get("sensitivity"):
        return [(point, point, {**overrides, **own}) for point, _, own in sensitivity_design(base, spec)]
    if spec.get("points"):
        return [(str(point), str(point), {**overrides, **(own or {})}) for point, own in spec["points"].items()]
    sweep = spec.get("sweep")
    if not sweep:
        return [("base", None, overrides)]
    return [(point_name(sweep["key"], v), v, {**overrides, sweep["key"]: v}) for v in sweep["values"]]


def sensitivity_design(cfg: dict, spec: dict) -> list[tuple[str, dict, dict]]:
    """[(point, {parameter: unit coordinate}, {key: value})] of a sensitivity study of `cfg`
    (endopipe.config.sensitivity.sample_points): its `times` and `ratio_to` read the main config
    with the study's overrides."""
    study_base = apply_overrides(copy.deepcopy(cfg), resolve_scaled(cfg, spec.get("overrides") or {}, "")[0])
    return sample_points(spec, functools.partial(_setting, study_base))


SCALE_KEY = "times"  # a study value {times: f} = f times the main config's value of that setting


def _setting(cfg: dict, dotted: str):
    node = cfg
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def resolve_scaled(base: dict, overrides: dict, where: str) -> tuple[dict, list[str]]:
    """(`overrides` with every {times: f} replaced by f times the value `base` has for that key,
    problems): a study states "the cytoplasm's modulus halved" as {times: 0.5}, so its points
    follow the main config's value instead of repeating it (config/README.md, "Studies")."""
    out, problems = {}, []
    for key, value in (overrides or {}).items():
        if not (isinstance(value, dict) and SCALE_KEY in value):
            out[key] = value
            continue
        factor, current = value[SCALE_KEY], _setting(base, key)
        if set(value) != {SCALE_KEY}:
            problems.append(f"{where}.{key}: {_show(value)} -- a scaled value has the one key {SCALE_KEY}, "
                            f"e.g. {{{SCALE_KEY}: 0.5}}")
        elif isinstance(factor, bool) or not isinstance(factor, (int, float)) or not math.isfinite(factor) \
                or factor <= 0:
            problems.append(f"{where}.{key}: {_show(value)} -- {SCALE_KEY} must be a positive finite number, "
                            f"e.g. {{{SCALE_KEY}: 0.5}}")
        elif isinstance(current, bool) or not isinstance(current, (int, float)):
            problems.append(f"{where}.{key}: {_show(value)} -- only a number setting can be scaled; "
                            f"{key} is {_show(current)}: give its value instead")
        else:
            out[key] = float(current) * float(factor)
    return out, problems


def study_problems(cfg: dict) -> list[str]:
    """Problems of the `studies` section beyond the schema (keys exist, points valid, cases exist)."""
    problems: list[str] = []
    leaves = config_leaf_paths()
    # A problem of the main config is reported once, not again for every study point that inherits it.
    # A point's problem at a key the main config already gets wrong (e.g. a scaled modulus that is
    # negative because the main one is) is that problem again, not one of the study's.
    try:
        check_config(_base_config(cfg))
        inherited: set[str] = set()
    except ConfigError as exc:
        inherited = set(exc.problems)
    inherited_keys = {_problem_key(p) for p in inherited}
    for name, spec in (cfg.get("studies") or {}).items():
        where = f"studies.{name}"
        if not spec.get("enabled", True):
            continue
        if not spec.get("runs"):
            problems.append(f"{where}.runs: {_show(spec.get('runs') or [])} (none given) -- an enabled study needs "
                            "at least one model/case/variant (e.g. runs: [suspended/tension/hybrid]), "
                            "or set enabled: false")
            continue
        for i, run in enumerate(spec.get("runs", [])):
            model, case, _ = parse_run(run)
            if case not in cases_by_model()[model]:
                problems.append(f"{where}.runs[{i}]: {run!r} -- model {model} has no case {case}; "
                                f"its cases: {', '.join(cases_by_model()[model])}")
        if spec.get("sensitivity"):
            sens_problems = sensitivity_problems(name, spec, functools.partial(_setting, cfg))
            if sens_problems:
                problems += sens_problems
                continue
        if spec.get("points") and spec.get("sweep"):
            problems.append(f"{where}: both sweep and points given -- give either sweep (one key over a list of "
                            "values) or points (named sets of overrides); a swept value can be a point, "
                            "e.g. points: {<name>: {<sweep key>: <value>}}")
            continue
        keys = [(f"{where}.overrides.{k}", k) for k in (spec.get("overrides") or {})]
        for point, own in (spec.get("points") or {}).items():
            keys += [(f"{where}.points.{point}.{k}", k) for k in (own or {})]
        for pname, param in ((spec.get("sensitivity") or {}).get("parameters") or {}).items():
            keys += [(f"{where}.sensitivity.parameters.{pname}.key", k) for k in parameter_keys(param)]
        if spec.get("sweep"):
            keys.append((f"{where}.sweep.key", spec["sweep"]["key"]))
            if spec["sweep"]["key"] in (spec.get("overrides") or {}):
                problems.append(f"{where}.sweep.key: {spec['sweep']['key']!r} -- is also in {where}.overrides; "
                                "give it in one place")
        bad_key = False
        for path, key in keys:
            if key.split(".")[0] in NOT_OVERRIDABLE:
                problems.append(f"{path}: {key!r} -- a study cannot change {key.split('.')[0]}; "
                                "give a setting of models, geometry, materials, mesh, topology, cases or solver")
                bad_key = True
            elif key not in leaves:
                problems.append(f"{path}: {key!r} -- not a config setting of study {name} (give a full dotted "
                                f"path like materials.actin_filament.prestrain){_key_hint(key, leaves)}")
                bad_key = True
        if bad_key:
            continue
        names = set()
        for point, value, overrides in _point_overrides(spec, cfg):
            if point in names:
                problems.append(f"{where}.sweep.values: {_show(spec['sweep']['values'])} -- two values give the "
                                f"same folder name {point!r}; give distinct values")
            names.add(point)
            label = f"{where}.points.{point}" if spec.get("points") else f"{where}.overrides"
            overrides, scale_problems = resolve_scaled(cfg, overrides, label)
            if scale_problems:
                problems += [p for p in scale_problems if p not in problems]
                continue
            try:
                checked_point_config(cfg, overrides)
            except ConfigError as exc:
                for p in exc.problems:
                    line = f"{_point_label(where, spec, point, value, p)} -- gives an invalid config: {p}"
                    if p in inherited or _problem_key(p) in inherited_keys:
                        continue
                    if line not in problems:  # an override's problem is shared by every point
                        problems.append(line)
    return problems


def _problem_key(problem: str) -> str:
    """The dotted key a config problem line starts with ('materials.x.y: -1.0 -- ...' -> 'materials.x.y')."""
    return problem.split(":", 1)[0].strip()


def _key_hint(key: str, leaves) -> str:
    """'; did you mean <setting>?' for a study key that is not a setting, else where to look."""
    same_name = sorted(p for p in leaves if p.rsplit(".", 1)[-1] == key.rsplit(".", 1)[-1])
    # a typo in a full path: the closest setting, else one whose every part is a close spelling
    near = (difflib.get_close_matches(key, sorted(leaves), n=1, cutoff=0.8) or _part_by_part(key, leaves)
            if "." in key else [])
    near = near or same_name
    if near:
        return f"; did you mean {', '.join(near)}?"
    below = sorted(p for p in leaves if p.startswith(key + "."))
    if below:
        return f"; it is a section: give one of its settings, e.g. {below[0]}"
    return "; see config/README.md for the keys"


def _part_by_part(key: str, leaves) -> list[str]:
    """The setting whose dotted parts are each a close spelling of the parts of `key`, if one is."""
    parts = key.split(".")
    found = [p for p in leaves if len(p.split(".")) == len(parts) and all(
        a == b or difflib.SequenceMatcher(None, a, b).ratio() >= 0.75 for a, b in zip(parts, p.split(".")))]
    return sorted(found)[:2]


def _under(path: str, key: str) -> bool:
    """A problem's config path is `key` or lies below it."""
    return path == key or path.startswith((key + ".", key + "["))


def _override_label(where: str, overrides: dict, path: str) -> str | None:
    """'studies.X.overrides.<key>: <value>' for the override `path` lies under, else None."""
    for key, override in (overrides or {}).items():
        if _under(path, key):
            return f"{where}.overrides.{key}: {_show(override)}"
    return None


def _point_label(where: str, spec: dict, point: str, value, problem: str) -> str:
    """'studies.X.overrides.<key>: <value>' when `problem` is about an override, else the sweep value,
    or for a `points` study 'studies.X.points.<point>.<key>: <value>' (the point's keys first)."""
    path = problem.split(":", 1)[0]
    if spec.get("sensitivity"):
        return f"{where}.sensitivity ({point})"
    if spec.get("points"):
        own = spec["points"][point] or {}
        for key, override in own.items():
            if _under(path, key):
                return f"{where}.points.{point}.{key}: {_show(override)}"
        label = _override_label(where, spec.get("overrides"), path)
        if label:
            return label
        # a check across keys (e.g. a nucleus that no longer fits): the point's key it names, if one
        for key, override in own.items():
            if re.search(rf"(?<![\w.]){re.escape(key)}(?![\w])", problem):
                return f"{where}.points.{point}.{key}: {_show(override)}"
        return f"{where}.points.{point}"
    sweep = spec.get("sweep") or {}
    if sweep and _under(path, sweep["key"]):
        return f"{where}.sweep.values: {_show(value)}"
    label = _override_label(where, spec.get("overrides"), path)
    if label:
        return label
    if spec.get("sweep"):
        return f"{where}.sweep.values: {_show(value)}"
    return f"{where}.overrides"


def expand_studies(cfg: dict) -> list[StudyPoint]:
    """Every point of every enabled study of a validated config, in config order."""
    points = []
    base = _base_config(cfg)
    main_key = _config_key(check_config(copy.deepcopy(base)))
    on_main = set(main_jobs(cfg))
    first_tree: dict[str, str] = {}  # config -> folder of the first point with it
    root = cfg.get("results_root", MAIN_ROOT)
    for name, spec in (cfg.get("studies") or {}).items():
        if not spec.get("enabled", True):
            continue
        for point, value, overrides in _point_overrides(spec, base):
            overrides, _ = resolve_scaled(base, overrides, f"studies.{name}")  # checked by study_problems
            point_cfg = checked_point_config(base, overrides)
            runs = with_reference_runs(parse_run(r) for r in spec["runs"])
            key, folder = _config_key(point_cfg), f"{root}/studies/{name}/{point}"
            shared = root if key == main_key and set(runs) <= on_main else first_tree.setdefault(key, folder)
            points.append(StudyPoint(name, point, value, point_cfg, runs, "" if shared == folder else shared, root))
    return points


def tree_jobs(points, root: str) -> tuple:
    """(model, case, variant) of every job of the study tree `root`: the union of its points' runs."""
    return tuple(dict.fromkeys(job for p in points if p.root == root for job in p.runs))


def _config_key(cfg: dict) -> str:
    """Configs compared by value: an int and the equal float are the same setting."""
    return canonical_json(cfg)
