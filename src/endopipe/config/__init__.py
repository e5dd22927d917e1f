"""Loading, default-filling and validation of the pipeline configuration.

The schema (`endopipe/schemas/config.schema.yaml`, JSON Schema draft 2020-12) is the single
source of keys, defaults and bounds; this module adds the checks a schema cannot express
(the nucleus fits inside the cell, a tube's inner diameter is below its outer one).  Every
problem is reported as one line ``<full.key.path>: <bad value> -- <what is allowed>``.
"""
from __future__ import annotations

import copy
import difflib
import functools
import hashlib
import json
import math
import os
import re
from importlib import resources
from pathlib import Path

import yaml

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


@functools.lru_cache(maxsize=1)
def _schema_cached() -> dict:
    text = resources.files("endopipe").joinpath(SCHEMA_RESOURCE).read_text(encoding="utf-8")
    return yaml.safe_load(text)


def load_schema() -> dict:
    """The configuration schema as a dict (a fresh copy)."""
    return copy.deepcopy(_schema_cached())


# ---------------------------------------------------------------------------- helpers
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


# ---------------------------------------------------------------------------- semantics
def _semantic_problems(cfg: dict, bad_paths: set[str]) -> list[str]:
    """Checks beyond the schema; sections with schema errors are skipped."""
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
    if ok("studies") and cfg.get("studies"):
        from endopipe.config.studies import study_problems

        problems += study_problems(cfg)
    if ok("validation"):
        problems += _validation_problems(cfg["validation"])
    if ok("validation", "studies"):
        name = cfg["validation"]["mesh_convergence_study"]
        study = (cfg.get("studies") or {}).get(name)
        if study is not None and (study.get("sweep") or {}).get("key") != "mesh.size_factor":
            problems.append(f"studies.{name}.sweep.key: {_show((study.get('sweep') or {}).get('key'))} -- the mesh "
                            "convergence study (validation.mesh_convergence_study) must sweep mesh.size_factor")
    if ok("materials.microtubule"):
        m = cfg["materials"]["microtubule"]
        if m["inner_diameter_um"] >= m["outer_diameter_um"]:
            problems.append(
                f"materials.microtubule.inner_diameter_um: {_num(m['inner_diameter_um'])} -- must be < "
                f"materials.microtubule.outer_diameter_um = {_num(m['outer_diameter_um'])}")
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
    return out


# ---------------------------------------------------------------------------- public API
def validate_config(cfg, source: str | None = None, layers=None) -> dict:
    """A validated deep copy of `cfg` with every default filled in; raises `ConfigError`.

    `layers`, [(label, mapping)] merged in order into `cfg`, lets the error say in which of them
    each bad key is set (`origin_hint`)."""
    try:
        return _validate_config(cfg, source)
    except ConfigError as exc:
        if not layers:
            raise
        raise ConfigError(exc.problems, exc.source, origin_hint(exc, layers), exc.single_key) from None


def _validate_config(cfg, source: str | None = None) -> dict:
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
    problems += _semantic_problems(cfg, bad)
    if problems:
        raise ConfigError(problems, source, single_key=single_key)
    return cfg


def parse_override(text: str) -> tuple[str, object]:
    """Split 'key.path=value' (value read as YAML) as given to `--set`."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError([f"--set {text!r}: not of the form key.path=value (e.g. mesh.size_factor=2)"])
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        raise ConfigError([f"{key}: {raw!r} -- not a valid YAML value ({exc.problem})"]) from None
    return key, value


def apply_overrides(cfg: dict, overrides: dict | None) -> dict:
    """Set each dotted 'a.b.c' key of `overrides` in a copy of `cfg` (nested dicts are merged)."""
    cfg = copy.deepcopy(cfg) if cfg else {}
    for dotted, value in (overrides or {}).items():
        parts = str(dotted).split(".")
        node = cfg
        for i, part in enumerate(parts[:-1]):
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                raise ConfigError([f"{'.'.join(parts[:i + 1])}: {_show(child)} -- is a value, not a section; "
                                   f"cannot set {dotted}"])
            node = child
        last = parts[-1]
        if isinstance(value, dict) and isinstance(node.get(last), dict):
            node[last] = _merge(node[last], value)
        else:
            node[last] = copy.deepcopy(value)
    return cfg


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def read_config_file(path) -> dict:
    """The mapping of a YAML config file as written (not validated); raises `ConfigError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError([f"config file {path}: cannot be read ({exc.strerror}); give an existing YAML file"]) from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError([f"config file {path}: not valid YAML -- {exc}"]) from None
    if raw is not None and not isinstance(raw, dict):
        raise ConfigError([f"<top level>: {_show(raw)} -- must be a mapping of keys to values"], str(path))
    return raw or {}


def load_config(path, overrides: dict | None = None) -> dict:
    """Read a YAML config file, apply dotted-key `overrides`, fill defaults and validate."""
    raw = read_config_file(path)
    return validate_config(apply_overrides(raw, overrides), source=str(Path(path)))


# ---------------------------------------------------------------------------- layered configs
def merge_configs(*layers: dict) -> dict:
    """Merge config mappings as Snakemake merges its config files and --config: key by key, a
    mapping into a mapping, any other value replacing the earlier one; later layers win."""
    out: dict = {}
    for layer in layers:
        out = _merge(out, layer or {})
    return out


def describe_layers(labels) -> str:
    """'a.yaml, then b.yaml, then --config' (each label once, in merge order)."""
    return ", then ".join(dict.fromkeys(labels))


def load_layered_config(paths, overrides: dict | None = None, overrides_label: str = "--set") -> dict:
    """Merge the config files `paths` in order (as Snakemake does), apply dotted-key `overrides`,
    fill defaults and validate; a `ConfigError` names the file each bad key comes from."""
    layers = [(str(p), read_config_file(p)) for p in paths]
    merged = apply_overrides(merge_configs(*(layer for _, layer in layers)), overrides)
    if overrides:
        layers.append((overrides_label, apply_overrides({}, overrides)))
    return validate_config(merged, source=describe_layers(label for label, _ in layers), layers=layers)


def _path_parts(path: str) -> list[str]:
    """'studies.demo.runs[0]' -> ['studies', 'demo', 'runs'] (a list entry is set with its list)."""
    return [p for p in re.sub(r"\[\d+\]", "", path).split(".") if p]


def _lookup(cfg, parts: list[str]) -> tuple[bool, object]:
    """(whether the mapping `cfg` sets the dotted path `parts` or a value above it, the value there).
    Study overrides hold dotted keys, so one key may span several parts."""
    node, i = cfg, 0
    while i < len(parts):
        if not isinstance(node, dict):
            return True, node  # a value set above the path replaces everything below it
        for j in range(len(parts), i, -1):
            key = ".".join(parts[i:j])
            if key in node:
                node, i = node[key], j
                break
        else:
            return False, None
    return True, node


_DOTTED_RE = re.compile(r"\b(?:models|geometry|materials|mesh|topology|cases|solver|output|studies|validation)"
                        r"(?:\.[A-Za-z0-9_]+)+")


def _problem_origins(problem: str, single_key: bool, layers) -> list[str]:
    """Labels of the layers a problem line's key(s) come from, or [] when none sets them."""
    lead = problem.split(": ", 1)[0]
    if " " in lead or lead.startswith("<"):
        return []
    exact = [lead]
    sections = []
    if lead.startswith("studies.") and "validation.mesh_convergence_study" in problem:
        exact.append("validation.mesh_convergence_study")
    elif not single_key and not lead.startswith(("studies.", "validation.")):
        # a check across keys (the nucleus fits inside the cell): the keys it names and its section
        exact += [p for p in _DOTTED_RE.findall(problem.split(" -- ", 1)[-1]) if p != lead]
        sections.append(".".join(_path_parts(lead)[:-1]))
    merged = merge_configs(*(layer for _, layer in layers))
    found: list[str] = []
    for path in exact:
        parts = _path_parts(path)
        while parts:  # a missing key: the section that should hold it
            setting = [label for label, layer in layers if _lookup(layer, parts)[0]]
            if setting:
                # a value set in several layers comes from the last; a section from all of them
                found += setting if isinstance(_lookup(merged, parts)[1], dict) else setting[-1:]
                break
            parts = parts[:-1]
    for path in sections:
        parts = _path_parts(path)
        found += [label for label, layer in layers if parts and _lookup(layer, parts)[0]]
    return list(dict.fromkeys(found))


def origin_hint(exc: ConfigError, layers) -> str:
    """Where to fix each problem of `exc`: the layer (config file, --config, --set) that sets its
    key; when that cannot be known exactly, the layers that may, or the merged files."""
    labels = list(dict.fromkeys(label for label, _ in layers))
    if len(labels) == 1:
        return f"Fix the key(s) above in {labels[0]}."
    lines = [f"Fix each key above where it is set ({describe_layers(labels)} are merged, later ones win):"]
    for problem in exc.problems:
        lead = problem.split(": ", 1)[0]
        origins = _problem_origins(problem, problem in exc.single_key, layers)
        if len(origins) == 1:
            where = f"in {origins[0]}"
        elif origins:
            where = f"in {' or '.join(origins)} (each sets a key this depends on)"
        else:
            where = f"in one of {', '.join(labels)}"
        line = f"  {lead}: {where}"
        if line not in lines:
            lines.append(line)
    return "\n".join(lines)


def snakemake_layers(configfiles, cli_configfiles, cli_config) -> list[tuple[str, dict]]:
    """The layers Snakemake merges into `config`, in order: the Snakefile's `configfile:` files,
    the --configfile files, then --config.  `configfiles` is Snakemake's list of every file read
    (the --configfile ones first), `cli_configfiles` the --configfile ones, `cli_config` the
    --config mapping.  Paths below the working directory are shown relative to it."""
    cli = [str(f) for f in cli_configfiles]
    directive = [str(f) for f in list(configfiles)[len(cli):]]

    def label(path):
        rel = os.path.relpath(os.path.abspath(path))
        return path if rel.startswith("..") else rel

    layers = []
    for path in directive + cli:
        try:
            layers.append((label(path), read_config_file(path)))
        except ConfigError:
            layers.append((label(path), {}))
    if cli_config:
        layers.append(("--config", _plain(cli_config)))
    return layers


def _plain(value):
    """A plain dict/list copy of a mapping (Snakemake holds --config in an immutable map)."""
    if hasattr(value, "items"):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


# ---------------------------------------------------------------------------- digests
def _numbers_as_float(value):
    if isinstance(value, dict):
        return {str(k): _numbers_as_float(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_numbers_as_float(v) for v in value]
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def canonical_json(value) -> str:
    """Compact JSON with sorted keys, numbers compared by value (170 and 170.0 give the same text)."""
    return json.dumps(_numbers_as_float(value), sort_keys=True, separators=(",", ":"), default=str)


def config_digest(value, length: int = 12) -> str:
    """The first `length` hex characters of the sha256 of `canonical_json(value)`."""
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()[:length]


def dump_config(cfg: dict) -> str:
    """The config as YAML, in the schema's key order."""
    return yaml.safe_dump(cfg, sort_keys=False, default_flow_style=False)


def write_config(cfg: dict, path, header: str = "") -> None:
    """Write `cfg` as YAML to `path`, leaving the file untouched when its text is unchanged."""
    path = Path(path)
    text = "".join(f"# {line}\n" for line in header.splitlines()) + dump_config(cfg)
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
