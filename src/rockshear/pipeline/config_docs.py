"""config/README.md: every config key, generated from the schema.

    python -m rockshear.pipeline.config_docs > config/README.md

The schema (pipeline/data/config.schema.yaml) is the one source: its types, defaults,
limits and descriptions become one table row per key. A test checks the file is current.
"""

import json
import sys

from .config import schema

HEADER = """# Configuration keys

Generated from `src/rockshear/pipeline/data/config.schema.yaml` by
`python -m rockshear.pipeline.config_docs > config/README.md`; do not edit by hand.

A config file holds only the keys it changes: it is merged over these defaults and
validated against the schema before any job starts. `config/config.yaml` is the study's
full campaign, `config/small.yaml` a smoke test of a few minutes.
{description}
"""

LIMITS = {
    "minimum": ">= {}",
    "exclusiveMinimum": "> {}",
    "maximum": "<= {}",
    "exclusiveMaximum": "< {}",
    "minItems": "at least {} items",
    "maxItems": "at most {} items",
    "minProperties": "at least {} entries",
    "enum": "one of {}",
    "const": "{}",
}


def _text(value):
    """Inline code for a YAML-ish value; '|' escaped for the table."""
    return f"`{json.dumps(value)}`".replace("|", "\\|")


def _type(node):
    if "oneOf" in node:
        return " or ".join(_type(option) for option in node["oneOf"])
    kind = node.get("type", "any")
    kind = " or ".join(kind) if isinstance(kind, list) else kind
    limits = [
        LIMITS[key].format(_text(node[key]) if key in ("enum", "const") else node[key])
        for key in LIMITS
        if key in node
    ]
    if kind == "array" and isinstance(node.get("items"), dict) and "type" in node["items"]:
        kind = f"array of {_type(node['items'])}"
    if kind == "any" and limits:  # an enum or a const says it all
        return ", ".join(limits)
    return kind + (f" ({', '.join(limits)})" if limits else "")


def _rows(properties, prefix=""):
    for name, node in properties.items():
        key = f"{prefix}{name}"
        description = " ".join(str(node.get("description", "")).split()).replace("|", "\\|")
        default = _text(node["default"]) if "default" in node else "required"
        if node.get("type") == "object" and "properties" in node:
            yield key, "section", "", description
            yield from _rows(node["properties"], f"{key}.")
        else:
            yield key, _type(node), default, description


def render(config_schema=None):
    """The README text for a schema (default: the package's)."""
    config_schema = config_schema or schema()
    description = " ".join(str(config_schema.get("description", "")).split())
    lines = [HEADER.format(description=f"\n{description}\n" if description else "")]
    for section, node in config_schema["properties"].items():
        lines.append(f"## `{section}`\n")
        if node.get("description"):
            lines.append(" ".join(str(node["description"]).split()) + "\n")
        lines.append("| key | type | default | meaning |")
        lines.append("| --- | --- | --- | --- |")
        rows = (
            _rows({section: node})
            if "properties" in node
            else [(section, _type(node), _text(node.get("default")), "")]
        )
        for key, kind, default, meaning in rows:
            if kind == "section" and key == section:
                continue
            lines.append(f"| `{key}` | {kind} | {default} | {meaning} |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.stdout.write(render())
