"""Config layers: reading YAML files, merging them as Snakemake does, dotted-key overrides
(`--set key.path=value`), and which layer a bad key comes from."""
from __future__ import annotations

import copy
import os
import re
from pathlib import Path

import yaml

from endopipe.config.schema import ConfigError, _show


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
    claim_key = re.search(r"validation\.(mesh_convergence|compression_as_stretch|modulus_insensitivity)_study", problem)
    if lead.startswith("studies.") and claim_key:
        exact.append(claim_key.group(0))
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
