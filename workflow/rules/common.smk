# Shared helpers: validate the config at parse time, derive the targets, hand the resolved
# config to the jobs.  No science here: every rule calls the `endopipe` command line.
import json

import endopipe
from snakemake.exceptions import WorkflowError

from endopipe.config import ConfigError, validate_config, write_config

try:
    CFG = validate_config(config, source="the Snakemake config (configfile + --config)")
except ConfigError as exc:
    raise WorkflowError(f"{exc}\nFix the key(s) above in config/config.yaml or in --config.") from None

MODELS = CFG["models"]
VERSION = endopipe.__version__
# The jobs read the resolved config (every default filled) from this file.  It is written by
# `onstart` (not in a dry run); its path is constant so the shell commands never change with
# the config.  Reruns on a config change come from each rule's `params`, which hold only the
# sections that rule reads.
RESOLVED_CONFIG = "results/config.resolved.yaml"

wildcard_constraints:
    model="|".join(["suspended", "adherent", "flat", "dome"]),


def config_of(*sections):
    """Params function: the config a rule reads for one model, as compact sorted JSON.

    Holds that model's geometry (the dome's includes the flat one it is built on) and the
    named top-level `sections`, so changing another model or section does not rerun the rule.
    """

    def params(wildcards):
        shapes = ["flat", "dome"] if wildcards.model == "dome" else [wildcards.model]
        picked = {"geometry": {m: CFG["geometry"][m] for m in shapes}}
        picked.update({k: CFG[k] for k in sections})
        return json.dumps(picked, sort_keys=True, separators=(",", ":"))

    return params


def all_targets():
    """Every final output for the models in config["models"]."""
    return [
        *expand("results/topology/{model}.{ext}", model=MODELS, ext=["json", "png"]),
        *expand("results/meshes/{model}{suffix}", model=MODELS, suffix=[".vtu", ".npz", "_quality.json"]),
        "results/meshes/quality.csv",
        "results/topology/counts.csv",
    ]


onstart:
    write_config(CFG, RESOLVED_CONFIG, header=f"resolved by endopipe {VERSION}; written at the start of each run")
