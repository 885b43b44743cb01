"""The campaign configuration: defaults from the JSON schema, a partial file merged over
them, and validation errors that name the key and the allowed values."""

import copy
import math
import re
from functools import lru_cache
from importlib import resources
from pathlib import Path

import jsonschema
import yaml


class _Loader(yaml.SafeLoader):
    """YAML 1.1 reads ``1.0e8`` as a string; engineers write stiffnesses that way."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def read_yaml(text):
    return yaml.load(text, Loader=_Loader)


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key path."""


def schema():
    """The config schema, a copy of its own for each caller (callers may change it)."""
    return copy.deepcopy(_parsed_schema())


@lru_cache(maxsize=1)
def _parsed_schema():
    # parsed once per process: a run reads it about ten times, at 40 ms a parse
    text = resources.files("rockshear.pipeline").joinpath("data/config.schema.yaml").read_text()
    return read_yaml(text)


def _fill_defaults(node, value):
    """Recursively fill missing keys of ``value`` from the schema's ``default`` entries."""
    if node.get("type") != "object" or not isinstance(value, dict):
        return value
    for key, sub in node.get("properties", {}).items():
        default = sub.get("default")
        if key not in value and "default" in sub:
            value[key] = copy.deepcopy(default)
        elif isinstance(default, dict) and isinstance(value.get(key), dict):
            # a partial mapping (e.g. one gradation) is merged over the default mapping
            value[key] = {**copy.deepcopy(default), **value[key]}
        if key in value:
            value[key] = _fill_defaults(sub, value[key])
    return value


def _types(node):
    """The JSON types a schema node allows, its oneOf/anyOf branches included."""
    kinds = node.get("type", [])
    kinds = {kinds} if isinstance(kinds, str) else set(kinds)
    for branch in node.get("oneOf", []) + node.get("anyOf", []):
        kinds |= _types(branch)
    return kinds


def _coerce_numbers(node, value):
    """Numeric strings where the schema wants a number, as numbers: Snakemake's YAML loader
    reads ``1e8`` as the string '1e8', the CLI's as 1e8; both must accept the same file."""
    if isinstance(value, dict):
        properties = node.get("properties", {})
        extra = node.get("additionalProperties")
        for key in value:
            sub = properties.get(key, extra if isinstance(extra, dict) else None)
            if sub is not None:
                value[key] = _coerce_numbers(sub, value[key])
        return value
    if isinstance(value, list):
        items = node.get("items")
        if isinstance(items, dict):
            return [_coerce_numbers(items, v) for v in value]
        return value
    kinds = _types(node)
    if isinstance(value, str) and kinds & {"number", "integer"} and "string" not in kinds:
        try:
            number = float(value.strip())
        except ValueError:
            return value
        if "number" in kinds:
            return number
        if number.is_integer():
            return int(number)
    return value


def _check_finite(value, path=()):
    """inf and nan pass every bound of the schema (or fail with a puzzling message)."""
    if isinstance(value, dict):
        for key, sub in value.items():
            _check_finite(sub, (*path, key))
    elif isinstance(value, list):
        for k, sub in enumerate(value):
            _check_finite(sub, (*path, k))
    elif isinstance(value, float) and not math.isfinite(value):
        key = ".".join(str(p) for p in path)
        raise ConfigError(f"config: {key}: {value} is not a finite number")


def _describe(error):
    path = ".".join(str(p) for p in error.absolute_path) or "(top level)"
    allowed = ""
    if error.validator == "minItems":
        allowed = f"; give at least {error.validator_value} value(s)"
    elif "enum" in error.schema:
        allowed = f"; allowed values: {error.schema['enum']}"
    elif error.validator == "additionalProperties":
        allowed = f"; known keys: {sorted(error.schema.get('properties', {}))}"
    elif "description" in error.schema:
        allowed = f"; expected: {error.schema['description']}"
    return f"config: {path}: {error.message}{allowed}"


# the box's length and width hold at least this many of the largest particles
BOX_TO_DMAX_MIN = 3.0
# two values of a list closer than this (relative) are one value (labels, folders, runs)
NEAR_DUPLICATE = 1e-3


def check_box_fits(config, gradation, key):
    """A box too small for the gradation fails in preparation as "high - low < 0"."""
    box = config["specimen"]["box"]
    d_max = config["gradations"][gradation]["d_max"]
    smallest = min(box["length"], box["width"])
    if smallest < BOX_TO_DMAX_MIN * d_max:
        raise ConfigError(
            f"config: specimen.box: length x width {box['length']:g} x {box['width']:g} m is too "
            f"small for gradation {gradation} of {key} (d_max {d_max:g} m); allowed: length and "
            f"width >= {BOX_TO_DMAX_MIN:g} x d_max = {BOX_TO_DMAX_MIN * d_max:g} m"
        )


def _check_distinct(values, key):
    for i, a in enumerate(values):
        for b in values[:i]:
            same = a == b
            if not same and isinstance(a, (int, float)) and isinstance(b, (int, float)):
                same = abs(a - b) <= NEAR_DUPLICATE * max(abs(a), abs(b))
            if a == b:
                raise ConfigError(f"config: {key}: {a!r} is given twice; allowed: distinct values")
            if same:
                raise ConfigError(
                    f"config: {key}: {b!r} and {a!r} are one value (relative difference below "
                    f"{NEAR_DUPLICATE:g}: same label, same run); allowed: distinct values"
                )


def _check_consistency(config):
    """Rules a JSON schema cannot express."""
    for name, g in config["gradations"].items():
        if not g["d_min"] < g["d_max"]:
            raise ConfigError(
                f"config: gradations.{name}: d_min ({g['d_min']}) must be below "
                f"d_max ({g['d_max']})"
            )
    for key, values in (
        ("test.normal_stresses_kpa", config["test"]["normal_stresses_kpa"]),
        ("calibration.stiffnesses", config["calibration"]["stiffnesses"]),
        ("campaign.gradations", config["campaign"]["gradations"]),
        (
            "preparation_study.normal_stresses_kpa",
            config["preparation_study"]["normal_stresses_kpa"],
        ),
    ):
        _check_distinct(values, key)
    known = sorted(config["gradations"])
    for key, names in (
        ("campaign.gradations", config["campaign"]["gradations"]),
        ("calibration.gradation", [config["calibration"]["gradation"]]),
    ):
        for name in names:
            if name not in config["gradations"]:
                raise ConfigError(f"config: {key}: unknown gradation {name!r}; allowed: {known}")
            check_box_fits(config, name, key)
    replicates = config["campaign"]["replicates"]
    if isinstance(replicates, dict):
        needed = sorted(
            set(config["campaign"]["gradations"]) | {config["calibration"]["gradation"]}
        )
        missing = [g for g in needed if g not in replicates]
        if missing:
            raise ConfigError(
                f"config: campaign.replicates: no count for gradation(s) {missing}; give one "
                f"per gradation of {needed}, or one number for all"
            )
    figures = config["figures"]
    if figures["snapshot_gradation"] not in (None, *config["campaign"]["gradations"]):
        raise ConfigError(
            f"config: figures.snapshot_gradation: {figures['snapshot_gradation']!r} is not "
            f"sheared in the campaign; allowed: {config['campaign']['gradations']} or null"
        )
    stresses = config["test"]["normal_stresses_kpa"]
    if figures["snapshot_normal_stress_kpa"] not in (None, *stresses):
        raise ConfigError(
            f"config: figures.snapshot_normal_stress_kpa: {figures['snapshot_normal_stress_kpa']}"
            f" is not a tested stress; allowed: {stresses} or null"
        )
    box = config["specimen"]["box"]
    travel = config["test"]["max_shear_strain"] * box["width"]
    if travel > box["wing_length"]:
        raise ConfigError(
            f"config: test.max_shear_strain: {config['test']['max_shear_strain']} needs "
            f"{travel * 1000:.0f} mm of travel but the wing plates are "
            f"{box['wing_length'] * 1000:.0f} mm long (specimen.box.wing_length); allowed: "
            f"<= {box['wing_length'] / box['width']:.3g}"
        )


def validate(config, check_consistency=True):
    """Fill defaults and validate in place; returns the config or raises ConfigError.

    ``check_consistency=False`` skips the rules that relate sections to each other, for a
    rule script that rebuilds a config from the slice it depends on (the whole config was
    checked when the workflow loaded)."""
    if config is None:
        config = {}
    if not isinstance(config, dict):
        raise ConfigError("config: the file must hold a mapping of keys")
    full = schema()
    _fill_defaults(full, config)
    _coerce_numbers(full, config)
    _check_finite(config)
    errors = sorted(
        jsonschema.Draft202012Validator(full).iter_errors(config), key=lambda e: list(e.path)
    )
    if errors:
        raise ConfigError(_describe(errors[0]))
    if check_consistency:
        _check_consistency(config)
    return config


def load_config(path=None):
    """The validated configuration of ``path`` (a YAML file), or the defaults when None."""
    if path is None:
        return validate({})
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"--config: file not found: {path}")
    with path.open() as f:
        try:
            data = read_yaml(f.read())
        except yaml.YAMLError as exc:
            raise ConfigError(f"--config: {path} is not valid YAML: {exc}") from None
    return validate(data)
