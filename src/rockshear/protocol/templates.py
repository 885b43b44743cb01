"""Clump templates as data: the shipped defaults and user additions from the config."""

from importlib import resources

import numpy as np
import yaml

from ..dem.clump import ClumpTemplate


def templates_from_mapping(mapping):
    """{name: [[x, y, z, r], ...]} -> list of ClumpTemplate (validated by name)."""
    templates = []
    for name, members in mapping.items():
        rows = np.asarray(members, dtype=np.float64)
        if rows.ndim != 2 or rows.shape[1] != 4:
            raise ValueError(
                f"templates.{name}: each member must be [x, y, z, radius], got shape {rows.shape}"
            )
        templates.append(ClumpTemplate(name, rows[:, :3], rows[:, 3]))
    return templates


def default_templates():
    """The four shipped crushed-rock shapes (elongated, flat, angular, bent)."""
    text = resources.files("rockshear.protocol").joinpath("data/clump_templates.yaml").read_text()
    return templates_from_mapping(yaml.safe_load(text))
