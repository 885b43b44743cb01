"""Where things are in a run file's snapshots: member spheres, contacts and the shear box.

Pure numpy over the run dataset (xarray); the engine is not imported.

Conventions (those of the run file):

- World frame (m): x across the box (length L), y the shear direction (width B), z up; the
  lower box spans 0 <= x <= L, 0 <= y <= B, 0 <= z <= z_s with the shear plane at
  z_s = H / 2 (H the nominal specimen height of the box config).
- ``body_quaternion`` is the unit quaternion q = (w, x, y, z), w the scalar part, that
  rotates a clump's principal frame into the world: v_world = R(q) v_principal.
- A member sphere's centre is c = x_body + R(q_body) offset, with ``sphere_offset`` in the
  clump's principal frame and ``body_position`` the clump centroid.
- Contacts are ragged: snapshot k owns ``snapshot_contact_count[k]`` consecutive entries of
  the ``contact`` dimension; ``contact_body2 = -1 - k`` marks wall k.
- The upper box and the top plate translate in +y by the shear displacement delta; the top
  plate sits at z = consolidated height + vertical displacement.
"""

import json

import numpy as np

CONTACT_VARIABLES = (
    "contact_body1",
    "contact_body2",
    "contact_point",
    "contact_normal",
    "contact_normal_force",
    "contact_force",
    "contact_branch",
)


def rotate(quaternion, vectors):
    """R(q) v for unit quaternions q = (w, x, y, z) (principal frame -> world).

    ``quaternion`` (..., 4) and ``vectors`` (..., 3) broadcast against each other. With
    t = 2 (q_vec x v): R(q) v = v + w t + q_vec x t.
    """
    q = np.asarray(quaternion, dtype=np.float64)
    v = np.asarray(vectors, dtype=np.float64)
    w, q_vec = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(q_vec, v)
    return v + w * t + np.cross(q_vec, t)


def require(run, *names):
    """Raise a ValueError naming the variables the run file lacks (older run files)."""
    missing = [n for n in names if n not in run]
    if missing:
        raise ValueError(
            f"the run file lacks {', '.join(missing)}: it predates these variables or has no "
            "snapshots; rerun it with the current rockshear"
        )


def sphere_centres(run, snapshot):
    """World centres (n_sphere, 3) in m of every member sphere at snapshot index ``snapshot``."""
    require(run, "sphere_body", "sphere_offset", "body_position", "body_quaternion")
    body = run["sphere_body"].values
    position = run["body_position"].values[snapshot][body]
    quaternion = run["body_quaternion"].values[snapshot][body]
    return position + rotate(quaternion, run["sphere_offset"].values)


def contacts_at(run, snapshot):
    """The contacts of snapshot index ``snapshot``: a Dataset of the contact_* variables."""
    counts = run["snapshot_contact_count"].values.astype(np.int64)
    start = int(counts[:snapshot].sum())
    return run[list(CONTACT_VARIABLES)].isel(contact=slice(start, start + int(counts[snapshot])))


def particle_contacts(contacts):
    """Only the particle-particle contacts (contact_body2 >= 0) of a contacts Dataset."""
    return contacts.isel(contact=np.nonzero(contacts["contact_body2"].values >= 0)[0])


def box_dimensions(run):
    """{"length", "width", "height", "wing_length"} of the shear box in m.

    From the run's ``config`` attribute (key ``box``, or ``specimen.box``): every run records
    the box it was sheared in, so the specimen file is not needed.
    """
    config = json.loads(run.attrs.get("config", "{}"))
    box = config.get("box") or config.get("specimen", {}).get("box")
    if not box:
        raise ValueError(
            "the run file carries no box geometry (its config attribute has neither 'box' "
            "nor 'specimen.box')"
        )
    return {k: float(box[k]) for k in ("length", "width", "height", "wing_length")}


def at_snapshot_time(run, name, snapshot):
    """A record variable (e.g. ``shear_displacement``) interpolated at the snapshot's time."""
    time = float(run["snapshot_time"].values[snapshot])
    return float(np.interp(time, run["time"].values, run[name].values))


def _rectangle(origin, u, v):
    """Corners (4, 3) of the rectangle origin, origin + u, origin + u + v, origin + v."""
    o, u, v = (np.asarray(a, dtype=np.float64) for a in (origin, u, v))
    return np.array([o, o + u, o + u + v, o + v])


def box_outline(run, snapshot):
    """The box walls at snapshot index ``snapshot``: {wall name: corners (4, 3) in m}.

    The lower box (bottom, four sides up to the shear plane z_s, and the wing at y > B) is
    fixed; the upper box (four sides from z_s up to max(H, top plate), the wing at y < delta)
    and the top plate are shifted by delta in +y, delta the shear displacement interpolated
    from the records at the snapshot's time. Corners go round each rectangle in order.
    """
    box = box_dimensions(run)
    L, B, wing = box["length"], box["width"], box["wing_length"]
    zs = 0.5 * box["height"]
    delta = at_snapshot_time(run, "shear_displacement", snapshot)
    top = float(run.attrs["consolidated_height"]) + at_snapshot_time(
        run, "vertical_displacement", snapshot
    )
    upper = max(box["height"], top) - zs
    ex, ey, ez = np.eye(3)
    return {
        "bottom": _rectangle([0, 0, 0], L * ex, B * ey),
        "lower_front": _rectangle([0, 0, 0], L * ex, zs * ez),
        "lower_back": _rectangle([0, B, 0], L * ex, zs * ez),
        "lower_left": _rectangle([0, 0, 0], B * ey, zs * ez),
        "lower_right": _rectangle([L, 0, 0], B * ey, zs * ez),
        "lower_wing": _rectangle([0, B, zs], L * ex, wing * ey),
        "upper_front": _rectangle([0, delta, zs], L * ex, upper * ez),
        "upper_back": _rectangle([0, B + delta, zs], L * ex, upper * ez),
        "upper_left": _rectangle([0, delta, zs], B * ey, upper * ez),
        "upper_right": _rectangle([L, delta, zs], B * ey, upper * ez),
        "upper_wing": _rectangle([0, delta - wing, zs], L * ex, wing * ey),
        "top_plate": _rectangle([0, delta, top], L * ex, B * ey),
    }


def nearest_snapshots(run, strains):
    """For each requested shear strain: (snapshot index, shear strain reached, exact).

    ``exact`` is True when a snapshot was requested at that strain (``snapshot_strain``).
    """
    requested = run["snapshot_strain"].values
    reached = run["snapshot_shear_strain"].values
    chosen = []
    for strain in strains:
        k = int(np.argmin(np.abs(reached - strain)))
        chosen.append((k, float(reached[k]), bool(np.isclose(requested[k], strain, atol=1e-9))))
    return chosen
