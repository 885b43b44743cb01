"""The study's tables 1 (gradations) and 2 (micro parameters), from the config and specimens."""

import pandas as pd


def gradation_table(gradations, specimens, box):
    """Table 1: particle size range per gradation, with what the generated specimens hold."""
    rows = []
    for attrs in specimens:
        name = str(attrs["gradation"])
        g = gradations[name]
        rows.append(
            {
                "gradation": name,
                "particle_size_min_cm": 100 * g["d_min"],
                "particle_size_max_cm": 100 * g["d_max"],
                "particles": int(attrs["particle_count"]),
                "bulk_density_kg_m3": float(attrs["bulk_density"]),
                "porosity": float(attrs["porosity"]),
                "box_to_d_max": min(box["length"], box["width"]) / g["d_max"],
            }
        )
    return pd.DataFrame(rows)


def micro_parameter_table(contact, stiffness, specimen):
    """Table 2: the contact parameters of particles and walls, N/m and 1."""
    wall = contact["wall_stiffness_factor"]
    rows = [
        ("particle normal stiffness (kn)_p", stiffness, "N/m"),
        ("particle shear stiffness (ks)_p", stiffness, "N/m"),
        ("particle friction coefficient f_p", contact["friction"], "1"),
        (
            "wall normal stiffness (kn)_w",
            stiffness * wall if stiffness != "calibrated" else f"{wall:g} x calibrated",
            "N/m",
        ),
        (
            "wall shear stiffness (ks)_w",
            stiffness * wall if stiffness != "calibrated" else f"{wall:g} x calibrated",
            "N/m",
        ),
        ("wall friction coefficient f_w", contact["wall_friction"], "1"),
        ("local damping coefficient", contact["local_damping"], "1"),
        ("solid density", specimen["solid_density"], "kg/m3"),
        ("target dry density", specimen["dry_density"], "kg/m3"),
    ]
    return pd.DataFrame(rows, columns=["parameter", "value", "units"])
