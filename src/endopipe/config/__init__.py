"""The pipeline configuration: load, fill the defaults from the schema, validate, merge layers,
apply overrides, expand studies.

`validate_config` and `load_config` are the entry points; the pieces live in
`endopipe.config.schema` (the schema and the checks of one config), `.layers` (files, merging,
`--set` overrides, the origin of a bad key), `.canonical` (canonical text and digests), `.studies`
(parameter studies and their points), `.targets` (the paper's numbers) and `.job_estimates`.
A study's points are validated with `schema.check_config`, so the studies never import this
module back.
"""
from __future__ import annotations

from pathlib import Path

from endopipe.config.canonical import canonical_json, config_digest, dump_config, write_config
from endopipe.config.layers import (apply_overrides, describe_layers, merge_configs, origin_hint,
                                    parse_override, read_config_file, snakemake_layers)
from endopipe.config.schema import ConfigError, check_config, format_path, load_schema
from endopipe.config.studies import study_problems

__all__ = ["ConfigError", "apply_overrides", "canonical_json", "check_config", "config_digest", "describe_layers",
           "dump_config", "format_path", "load_config", "load_layered_config", "load_schema", "merge_configs",
           "origin_hint", "parse_override", "read_config_file", "snakemake_layers", "validate_config",
           "validated_section", "write_config"]


def validate_config(cfg, source: str | None = None, layers=None) -> dict:
    """A validated deep copy of `cfg` with every default filled in; raises `ConfigError`.

    `layers`, [(label, mapping)] merged in order into `cfg`, lets the error say in which of them
    each bad key is set (`origin_hint`)."""
    try:
        return check_config(cfg, source, study_problems)
    except ConfigError as exc:
        if not layers:
            raise
        raise ConfigError(exc.problems, exc.source, origin_hint(exc, layers), exc.single_key) from None


def validated_section(cfg, section: str) -> dict:
    """One top-level section of `cfg` with every default filled from the schema and checked
    (the rest of the config left at its defaults); raises `ConfigError` naming each bad key.
    A section of a config read with `load_config` comes back unchanged."""
    return validate_config({section: (cfg or {}).get(section)})[section]


def load_config(path, overrides: dict | None = None) -> dict:
    """Read a YAML config file, apply dotted-key `overrides`, fill defaults and validate."""
    raw = read_config_file(path)
    return validate_config(apply_overrides(raw, overrides), source=str(Path(path)))


def load_layered_config(paths, overrides: dict | None = None, overrides_label: str = "--set") -> dict:
    """Merge the config files `paths` in order (as Snakemake does), apply dotted-key `overrides`,
    fill defaults and validate; a `ConfigError` names the file each bad key comes from."""
    layers = [(str(p), read_config_file(p)) for p in paths]
    merged = apply_overrides(merge_configs(*(layer for _, layer in layers)), overrides)
    if overrides:
        layers.append((overrides_label, apply_overrides({}, overrides)))
    return validate_config(merged, source=describe_layers(label for label, _ in layers), layers=layers)
