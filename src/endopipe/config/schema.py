"""The configuration schema and the checks of one config against it.

The schema (`endopipe/schemas/config.schema.yaml`, JSON Schema draft 2020-12, with the load
cases' keys from the fragments beside their modules, `endopipe.job.cases.schema`) is the single
source of keys, defaults and bounds; this module fills the defaults and adds the checks a
schema cannot express (the nucleus fits inside the cell, a tube's inner diameter is below its
outer one).  Every problem is reported as one line
``<full.key.path>: <bad value> -- <what is allowed>``.
"""
from __future__ import annotations

import copy
import difflib
import functools
import math
import re
from importlib import resources

import yaml

from endopipe.config.solve_reads import case_solver


SCHEMA_RESOURCE = "schemas/config.schema.yaml"


# YAML 1.1 (PyYAML) reads "1e6" or "1.2e9" as text: accept YAML 1.2 numbers where the schema wants one.
_FLOAT_RE = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class ConfigError(ValueError):
    """An invalid configuration; `problems` holds one line per problem."""

    def __init__(self, problems: list[str], source: str | None = None, hint: str = "",
                 single_key: set[str] | frozenset = frozenset()):
        self.problems = list(problems)
        self.source = source
        self.hint = hint
        # problems about one key alone (schema errors); the others are checks across keys
        self.single_key = frozenset(single_key)
        head = f"invalid configuration{f' in {source}' if source else ''} ({len(self.problems)} problem(s)):"
        super().__init__("\n".join([head] + [f"  {p}" for p in self.problems] + ([hint] if hint else [])))


def _schema_cached() -> dict:
    """The schema with the load cases' keys filled in (`endopipe.job.cases.schema`), per set of
    registered case modules."""
    from endopipe.job.cases import case_module_names

    return _schema_of(case_module_names())


@functools.lru_cache(maxsize=4)
def _schema_of(case_modules: tuple) -> dict:
    from endopipe.job.cases.schema import cases_schema

    text = resources.files("endopipe").joinpath(SCHEMA_RESOURCE).read_text(encoding="utf-8")
    schema = yaml.safe_load(text)
    cases = schema["properties"]["cases"]
    cases["properties"] = cases_schema(cases["properties"], schema["properties"]["solver"]["properties"])
    return schema


def load_schema() -> dict:
    """The configuration schema as a dict (a fresh copy)."""
    return copy.deepcopy(_schema_cached())


def format_path(path) -> str:
    """'geometry.suspended.cell_diameter_um' / 'models[1]' from a sequence of keys and indices."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "<top level>"


def _show(value) -> str:
    if value is None:
        return "null (empty)"
    text = repr(value) if isinstance(value, str) else yaml.safe_dump(value, default_flow_style=True).strip()
    if text.endswith("\n..."):
        text = text[:-4].strip()
    return text if len(text) <= 80 else text[:77] + "..."


def _num(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _types(schema: dict) -> set[str]:
    t = schema.get("type", ())
    return {t} if isinstance(t, str) else set(t)


def _fill_defaults(value, schema: dict):
    """Return `value` with missing keys set from the schema's defaults, recursively."""
    if "object" in _types(schema) and "properties" in schema:
        if value is None:  # a section header with everything commented out
            value = {}
        if not isinstance(value, dict):
            return value
        for key, sub in schema["properties"].items():
            if key not in value:
                if "default" in sub:
                    value[key] = copy.deepcopy(sub["default"])
                elif "object" in _types(sub):
                    value[key] = _fill_defaults({}, sub)
            else:
                value[key] = _fill_defaults(value[key], sub)
        order = list(schema["properties"]) + [k for k in value if k not in schema["properties"]]
        return {k: value[k] for k in order if k in value}
    return _coerce_numbers(value, schema)  # named entries (studies, tolerances): numbers read, no defaults


def _coerce_numbers(value, schema: dict):
    """`value` with every numeric string at a number or integer setting read as a number, recursively
    through properties, named entries and list items (no default filled): Snakemake hands nested
    --config values over as strings, e.g. studies='{s: {sensitivity: {samples: 4}}}'."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            sub = (schema.get("properties") or {}).get(key) or next(
                (s for pattern, s in (schema.get("patternProperties") or {}).items() if re.match(pattern, key)), None)
            out[key] = _coerce_numbers(item, sub) if sub else item
        return out
    if isinstance(value, list) and isinstance(schema.get("items"), dict):
        return [_coerce_numbers(v, schema["items"]) for v in value]
    if _types(schema) & {"number", "integer"} and isinstance(value, str) and _FLOAT_RE.match(value.strip()):
        number = float(value)
        if "integer" in _types(schema) and number.is_integer():
            return int(number)
        return number
    return value


def _describe(error) -> list[str]:
    """Turn one jsonschema error into message lines."""
    path = list(error.absolute_path)
    where = format_path(path)
    value, schema, kind = error.instance, error.schema, error.validator
    reason = schema.get("x-bound-reason")
    tail = f" ({reason})" if reason else ""
    if kind == "additionalProperties":
        if "x-name-pattern" in schema:  # a map of user-chosen names (studies, tolerances)
            names = {k for k in value if not any(re.match(p, k) for p in schema.get("patternProperties", {}))}
            return [f"{format_path(path + [k])}: {k!r} -- not a valid name here: must be {schema['x-name-pattern']}"
                    for k in sorted(names)]
        allowed = list(schema.get("properties", {}))
        extra = sorted(k for k in value if k not in schema.get("properties", {}))
        return [f"{format_path(path + [k])}: unknown key -- allowed keys here: {', '.join(allowed)}{_did_you_mean(k, allowed)}"
                for k in extra]
    if kind == "pattern":
        allowed = schema.get("x-pattern-reason", f"text matching {error.validator_value}")
        return [f"{where}: {_show(value)} -- must be {allowed}"]
    if kind == "type":
        names = {"number": "a number", "integer": "an integer", "object": "a mapping of keys to values",
                 "array": "a list", "string": "a text value", "boolean": "true or false"}
        want = " or ".join(names.get(t, t) for t in sorted(_types(schema)))
        return [f"{where}: {_show(value)} -- must be {want}"]
    if kind == "enum":
        return [f"{where}: {_show(value)} -- must be one of {', '.join(_show(v) for v in error.validator_value)}"]
    bounds = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}
    if kind in bounds:
        return [f"{where}: {_show(value)} -- must be {bounds[kind]} {_num(error.validator_value)}{tail}"]
    if kind == "uniqueItems":
        return [f"{where}: {_show(value)} -- must list each entry at most once"]
    if kind == "minItems":
        return [f"{where}: {_show(value)} -- must list at least {error.validator_value} entr{'y' if error.validator_value == 1 else 'ies'}"]
    if kind == "required":
        missing = [k for k in error.validator_value if isinstance(value, dict) and k not in value]
        return [f"{format_path(path + [k])}: missing -- this key is required here" for k in missing]
    return [f"{where}: {_show(value)} -- {error.message}"]


def _did_you_mean(name, allowed) -> str:
    """'; did you mean x?' for a close spelling of `name` among `allowed`, else ''."""
    near = difflib.get_close_matches(str(name), [str(a) for a in allowed], n=1, cutoff=0.75)
    return f"; did you mean {near[0]}?" if near else ""


def _sort_key(error):
    return [str(p) for p in error.absolute_path]


def _semantic_problems(cfg: dict, bad_paths: set[str], study_problems=None) -> list[str]:
    """Checks beyond the schema; sections with schema errors are skipped.  `study_problems`,
    given by `endopipe.config.validate_config`, checks the `studies` section's points."""
    problems: list[str] = []

    def ok(*sections: str) -> bool:
        return not any(p == s or p.startswith(s + ".") or s.startswith(p + ".") for s in sections for p in bad_paths)

    geo = cfg.get("geometry", {})
    if ok("geometry.suspended"):
        g = geo["suspended"]
        if g["nucleus_diameter_um"] >= g["cell_diameter_um"]:
            problems.append(
                f"geometry.suspended.nucleus_diameter_um: {_num(g['nucleus_diameter_um'])} -- must be < "
                f"geometry.suspended.cell_diameter_um = {_num(g['cell_diameter_um'])} (the nucleus must fit inside the cell)")
    if ok("geometry.adherent"):
        problems += _adherent_problems(geo["adherent"])
    if ok("geometry.flat"):
        g = geo["flat"]
        top = g["nucleus_bottom_gap_um"] + g["nucleus_height_um"]
        if top >= g["thickness_um"]:
            problems.append(
                f"geometry.flat.nucleus_height_um: {_num(g['nucleus_height_um'])} -- nucleus_bottom_gap_um + "
                f"nucleus_height_um = {top:g} must be < thickness_um = {_num(g['thickness_um'])} "
                "(the nucleus must fit inside the cell)")
        width = math.sqrt(3.0) * g["edge_um"]
        if g["nucleus_horizontal_axis_um"] >= width:
            problems.append(
                f"geometry.flat.nucleus_horizontal_axis_um: {_num(g['nucleus_horizontal_axis_um'])} -- must be < "
                f"2 x the hexagon's inradius = sqrt(3) x edge_um = {width:g} (the nucleus must fit inside the cell)")
    if ok("geometry.flat", "geometry.dome"):
        g, d = geo["flat"], geo["dome"]
        inradius = 0.5 * math.sqrt(3.0) * g["edge_um"]
        semi = 0.5 * g["nucleus_horizontal_axis_um"]
        r = d["dome_radius_um"]
        if not semi < r < inradius:
            problems.append(
                f"geometry.dome.dome_radius_um: {_num(r)} -- must be > the nucleus horizontal semi-axis "
                f"({semi:g}, geometry.flat.nucleus_horizontal_axis_um / 2) and < the hexagon's inradius "
                f"({inradius:g}, sqrt(3)/2 x geometry.flat.edge_um) so the raised region covers the nucleus "
                "and stays inside the cell")
    if ok("solver"):
        problems += _increment_control_problems(cfg["solver"], "solver")
        for model, cases in (cfg.get("cases") or {}).items():
            for case, section in (cases or {}).items():
                if isinstance(section, dict) and section.get("solver") and ok(f"cases.{model}.{case}.solver"):
                    problems += _increment_control_problems(case_solver(cfg, model, case),
                                                            f"cases.{model}.{case}.solver", set(section["solver"]))
    if ok("studies") and cfg.get("studies") and study_problems is not None:
        problems += study_problems(cfg)
    if ok("validation"):
        problems += _validation_problems(cfg["validation"])
    if ok("validation", "studies"):
        name = cfg["validation"]["mesh_convergence_study"]
        study = (cfg.get("studies") or {}).get(name)
        if study is not None and (study.get("sweep") or {}).get("key") != "mesh.size_factor":
            problems.append(f"studies.{name}.sweep.key: {_show((study.get('sweep') or {}).get('key'))} -- the mesh "
                            "convergence study (validation.mesh_convergence_study) must sweep mesh.size_factor")
        problems += _claim_study_problems(cfg)
    if ok("models", "geometry.monolayer", "materials.junction") and "monolayer" in cfg.get("models", ()):
        if geo["monolayer"]["junction"] == "springs" and cfg["materials"]["junction"]["normal_stiffness_Pa_per_um"] is None:
            problems.append(
                "materials.junction.normal_stiffness_Pa_per_um: not set -- geometry.monolayer.junction is springs, "
                "which needs a stiffness per junction area (Pa/um); no published value is assumed, so give one, "
                "or choose geometry.monolayer.junction: tied")
    if ok("materials.microtubule"):
        m = cfg["materials"]["microtubule"]
        if m["inner_diameter_um"] >= m["outer_diameter_um"]:
            problems.append(
                f"materials.microtubule.inner_diameter_um: {_num(m['inner_diameter_um'])} -- must be < "
                f"materials.microtubule.outer_diameter_um = {_num(m['outer_diameter_um'])}")
    return problems


MODULUS_POINTS = ("default", "moduli_x0.5", "moduli_x2", "nucleus_ratio_x0.5", "nucleus_ratio_x2")


def _increment_control_problems(solver: dict, prefix: str, own_keys=None) -> list[str]:
    """hard_iterations must be 0 (off) or exceed easy_iterations, in `solver` (the section at
    `prefix`; for a case's own settings `own_keys` are the keys it gives, the rest the solver
    section's)."""
    hard, easy = solver["hard_iterations"], solver["easy_iterations"]
    if not hard or hard > easy:
        return []

    def where(key):
        return f"{prefix}.{key}" if own_keys is None or key in own_keys else f"solver.{key}"

    return [f"{where('hard_iterations')}: {hard} -- must be 0 (off) or larger than {where('easy_iterations')} = "
            f"{easy} (an increment cannot be easy and hard at once)"]


def _claim_study_problems(cfg: dict) -> list[str]:
    """The studies the `claim_*` validation rows read have the runs and points those rows compare."""
    problems = []
    studies = cfg.get("studies") or {}
    name = cfg["validation"]["compression_as_stretch_study"]
    study = studies.get(name)
    if study is not None and study.get("enabled", True):
        runs = [str(r).split("/") for r in study.get("runs") or []]
        paired = {v for m, c, v in runs if m == "flat" and c == "biaxial"} & {
            v for m, c, v in runs if m == "flat" and c == "compression"}
        if not paired:
            problems.append(f"studies.{name}.runs: {_show(study.get('runs'))} -- the compression-as-stretch study "
                            "(validation.compression_as_stretch_study) needs flat/biaxial/<variant> and "
                            "flat/compression/<variant> of one variant, e.g. [flat/biaxial/hybrid, flat/compression/hybrid]")
        key = "cases.flat.compression.compression_from_biaxial"
        points = study.get("points") or {"": {}}
        if not all({**(study.get("overrides") or {}), **(own or {})}.get(key) is True for own in points.values()):
            problems.append(f"studies.{name}.overrides: {_show(study.get('overrides') or {})} -- the compression-as-stretch "
                            f"study (validation.compression_as_stretch_study) compresses to the stretch's thickness "
                            f"strain: give {key}: true")
    name = cfg["validation"]["modulus_insensitivity_study"]
    study = studies.get(name)
    if study is not None and study.get("enabled", True):
        missing = [p for p in MODULUS_POINTS if p not in (study.get("points") or {})]
        if missing:
            problems.append(f"studies.{name}.points: {_show(sorted(study.get('points') or {}))} -- the modulus study "
                            f"(validation.modulus_insensitivity_study) needs the points {', '.join(MODULUS_POINTS)}; "
                            f"missing: {', '.join(missing)}")
        if not any(str(r).startswith("flat/biaxial/") for r in study.get("runs") or []):
            problems.append(f"studies.{name}.runs: {_show(study.get('runs'))} -- the modulus study "
                            "(validation.modulus_insensitivity_study) needs a flat/biaxial run, e.g. flat/biaxial/no_CSK")
    return problems


def _validation_problems(v: dict) -> list[str]:
    from endopipe.config.targets import is_check_id, target_ids

    out = []
    for key in v["tolerances"]:
        if key not in target_ids():
            out.append(f"validation.tolerances.{key}: unknown target id{_did_you_mean(key, target_ids())} -- "
                       f"ids of the paper targets: {', '.join(target_ids())}")
    for i, key in enumerate(v["required"]):
        if not is_check_id(key):
            out.append(f"validation.required[{i}]: {key!r} -- not a validation row id: give a paper target id, "
                       "a consistency_* or dome_vs_flat_nucleus_eps1 check, or stiffening_{model}_{case}_{variant} "
                       "(list in config/README.md)")
    return out


def _adherent_problems(g: dict) -> list[str]:
    """The cap's checks (its keys passed the schema: numbers)."""
    return list(_adherent_geometry_problems(tuple(float(g[k]) for k in ADHERENT_KEYS)))


ADHERENT_KEYS = ("base_diameter_um", "height_um", "nucleus_horizontal_axis_um", "nucleus_height_um",
                 "nucleus_center_height_um")


@functools.lru_cache(maxsize=64)
def _adherent_geometry_problems(values: tuple) -> tuple:
    """The cap's checks of the values of ADHERENT_KEYS, cached: every study point checks the same
    geometry again, and the meridian scan costs 5 ms."""
    g = dict(zip(ADHERENT_KEYS, values))
    a, h = 0.5 * g["base_diameter_um"], g["height_um"]
    out = []
    if h > a:
        out.append(f"geometry.adherent.height_um: {_num(h)} -- must be <= half of base_diameter_um = {a:g} "
                   "(the cell is a spherical cap, at most a hemisphere)")
    big_r = (a * a + h * h) / (2.0 * h)
    z_sphere = h - big_r
    ha, hc, zc = 0.5 * g["nucleus_horizontal_axis_um"], 0.5 * g["nucleus_height_um"], g["nucleus_center_height_um"]
    if zc - hc <= 0.0:
        out.append(f"geometry.adherent.nucleus_center_height_um: {_num(zc)} -- must be > nucleus_height_um / 2 = "
                   f"{hc:g} (the nucleus must lie above the substrate z = 0)")
    # The nucleus is axisymmetric: sample its meridian ellipse and compare with the cap's sphere.
    t = [math.pi * (k / 2000.0 - 0.5) for k in range(2001)]
    reach = max(math.hypot(ha * math.cos(s), zc + hc * math.sin(s) - z_sphere) for s in t)
    if reach >= big_r:
        out.append(
            f"geometry.adherent.nucleus_horizontal_axis_um: {_num(g['nucleus_horizontal_axis_um'])} -- the nucleus "
            f"(horizontal axis {2 * ha:g}, height {2 * hc:g}, centre at z = {zc:g}) must fit inside the cap "
            f"(base diameter {2 * a:g}, height {h:g}); it reaches {reach - big_r:.3g} um beyond the cell surface")
    return tuple(out)


def check_config(cfg, source: str | None = None, study_problems=None) -> dict:
    """A deep copy of `cfg` with every default filled in, checked against the schema and by the
    checks a schema cannot express; raises `ConfigError` listing every problem.  The points of
    `studies` are checked only when `study_problems` (cfg -> [problem]) is given."""
    import jsonschema

    schema = _schema_cached()
    cfg = {} if cfg is None else copy.deepcopy(cfg)
    if not isinstance(cfg, dict):
        raise ConfigError([f"<top level>: {_show(cfg)} -- must be a mapping of keys to values"], source)
    cfg = _fill_defaults(cfg, schema)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=_sort_key)
    problems = [line for e in errors for line in _describe(e)]
    # An unknown key does not spoil the known keys beside it.
    bad = {format_path(e.absolute_path) for e in errors if e.validator != "additionalProperties"}
    single_key = set(problems)
    problems += _semantic_problems(cfg, bad, study_problems)
    if problems:
        raise ConfigError(problems, source, single_key=single_key)
    return cfg
