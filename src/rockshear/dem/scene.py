"""Building a scene: clumps, single spheres and rectangular walls, validated by name.

The Scene collects bodies one by one (Python lists, done once) and ``build`` turns them into
the engine's flat arrays. Every input error names the field and the allowed values.
"""

import numpy as np

from . import state as S
from .clump import ClumpTemplate, scale_clump, union_mass_properties
from .vector import matrix_from_quaternion, quaternion_from_matrix


def _vector(value, field, owner):
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{owner}: {field} must be 3 finite numbers, got {value!r}")
    return v


def _positive(value, field, owner):
    v = float(value)
    if not (np.isfinite(v) and v > 0.0):
        raise ValueError(f"{owner}: {field} must be a positive finite number, got {value!r}")
    return v


def _non_negative(value, field, owner):
    v = float(value)
    if not (np.isfinite(v) and v >= 0.0):
        raise ValueError(f"{owner}: {field} must be >= 0, got {value!r}")
    return v


def _unit(value, field, owner):
    v = _vector(value, field, owner)
    if abs(np.linalg.norm(v) - 1.0) > 1e-9:
        raise ValueError(
            f"{owner}: {field} must be a unit vector (|{field}| = 1), got |{field}| = "
            f"{np.linalg.norm(v):.6g}"
        )
    return v


def _rotation(value, owner):
    r = np.asarray(value if value is not None else np.eye(3), dtype=np.float64)
    if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-9) or np.linalg.det(r) < 0:
        raise ValueError(f"{owner}: rotation must be a proper 3x3 rotation matrix")
    return r


class Scene:
    """Bodies and walls inside an axis-aligned domain (metres); leaving it is an error."""

    def __init__(self, domain_lo, domain_hi):
        self.domain_lo = _vector(domain_lo, "domain_lo", "scene")
        self.domain_hi = _vector(domain_hi, "domain_hi", "scene")
        if np.any(self.domain_hi <= self.domain_lo):
            raise ValueError("scene: domain_hi must exceed domain_lo on every axis")
        self.templates = {}
        self._template_properties = {}
        self._bodies = []
        self._walls = []

    # --- templates and bodies ------------------------------------------------------------
    def add_template(self, template: ClumpTemplate):
        """Register a clump template under its name; returns its id."""
        if template.name in self.templates:
            raise ValueError(f"scene: clump template {template.name!r} is already registered")
        self._template_properties[template.name] = union_mass_properties(
            template.centres, template.radii
        )
        self.templates[template.name] = template
        return list(self.templates).index(template.name)

    def template_properties(self, name):
        """Unit-density MassProperties of a registered template."""
        return self._template_properties[name]

    def add_clump(self, template, position, volume, density, rotation=None, **material):
        """A clump of the named template scaled to ``volume`` (m^3), mass density*volume.

        ``rotation`` (3x3) turns the template frame into the world frame; the body itself is
        stored in its principal frame. Returns the body index.
        """
        if template not in self.templates:
            raise ValueError(
                f"clump: unknown template {template!r}; known templates: {sorted(self.templates)}"
            )
        owner = f"clump {len(self._bodies)} ({template})"
        clump = scale_clump(
            self.templates[template],
            _positive(volume, "volume", owner),
            _positive(density, "density", owner),
            self._template_properties[template],
        )
        # world = rotation @ template frame, template frame = template_to_body.T @ body frame
        body_to_world = _rotation(rotation, owner) @ clump.template_to_body.T
        return self._add_body(
            owner,
            position,
            quaternion_from_matrix(body_to_world),
            clump.offsets,
            clump.radii,
            clump.mass,
            clump.principal_inertia,
            list(self.templates).index(template),
            **material,
        )

    def add_sphere(self, position, radius, density, **material):
        """A single sphere body; returns the body index."""
        owner = f"sphere {len(self._bodies)}"
        radius = _positive(radius, "radius", owner)
        mass = _positive(density, "density", owner) * 4.0 / 3.0 * np.pi * radius**3
        inertia = np.full(3, 0.4 * mass * radius**2)
        return self._add_body(
            owner,
            position,
            np.array([1.0, 0, 0, 0]),
            np.zeros((1, 3)),
            [radius],
            mass,
            inertia,
            -1,
            **material,
        )

    def _add_body(
        self,
        owner,
        position,
        quaternion,
        offsets,
        radii,
        mass,
        principal_inertia,
        template,
        normal_stiffness=1e8,
        shear_stiffness=None,
        friction=0.6,
        velocity=(0.0, 0.0, 0.0),
        angular_velocity=(0.0, 0.0, 0.0),
    ):
        position = _vector(position, "position", owner)
        radii = np.asarray(radii, dtype=np.float64)
        if np.any(~np.isfinite(radii)) or np.any(radii <= 0.0):
            raise ValueError(f"{owner}: radius must be positive, got {radii.tolist()}")
        mass = _positive(mass, "mass", owner)
        principal_inertia = np.asarray(principal_inertia, dtype=np.float64)
        if np.any(principal_inertia <= 0.0):
            raise ValueError(f"{owner}: principal inertia must be positive")
        shear_stiffness = normal_stiffness if shear_stiffness is None else shear_stiffness
        self._bodies.append(
            dict(
                position=position,
                quaternion=np.asarray(quaternion, dtype=np.float64),
                offsets=np.asarray(offsets, dtype=np.float64).reshape(-1, 3),
                radii=radii,
                mass=mass,
                inertia=principal_inertia,
                template=int(template),
                kn=_positive(normal_stiffness, "normal_stiffness", owner),
                ks=_positive(shear_stiffness, "shear_stiffness", owner),
                friction=_non_negative(friction, "friction", owner),
                velocity=_vector(velocity, "velocity", owner),
                angular_velocity=_vector(angular_velocity, "angular_velocity", owner),
            )
        )
        return len(self._bodies) - 1

    # --- walls -----------------------------------------------------------------------------
    def add_wall(
        self,
        centre,
        normal,
        axis_u,
        half_u,
        half_v,
        normal_stiffness=1e9,
        shear_stiffness=None,
        friction=0.0,
        velocity=(0.0, 0.0, 0.0),
    ):
        """A rectangle: centre, unit normal (towards the particles), one in-plane unit axis
        ``axis_u``, half extents along axis_u and axis_v = normal x axis_u. Returns its index."""
        owner = f"wall {len(self._walls)}"
        normal = _unit(normal, "normal", owner)
        axis_u = _unit(axis_u, "axis_u", owner)
        if abs(normal @ axis_u) > 1e-9:
            raise ValueError(f"{owner}: axis_u must be perpendicular to the normal")
        shear_stiffness = normal_stiffness if shear_stiffness is None else shear_stiffness
        self._walls.append(
            dict(
                centre=_vector(centre, "centre", owner),
                normal=normal,
                axis_u=axis_u,
                axis_v=np.cross(normal, axis_u),
                half_u=_positive(half_u, "half_u", owner),
                half_v=_positive(half_v, "half_v", owner),
                kn=_positive(normal_stiffness, "normal_stiffness", owner),
                ks=_positive(shear_stiffness, "shear_stiffness", owner),
                friction=_non_negative(friction, "friction", owner),
                velocity=_vector(velocity, "velocity", owner),
            )
        )
        return len(self._walls) - 1

    @property
    def n_bodies(self):
        return len(self._bodies)

    # --- arrays ------------------------------------------------------------------------------
    def build(self):
        """(Bodies, Spheres, Walls) arrays for the engine."""
        if not self._bodies:
            raise ValueError("scene: no bodies to simulate")
        b = self._bodies
        counts = np.array([len(x["radii"]) for x in b])
        first_sphere = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        n = len(b)
        quaternion = np.array([x["quaternion"] for x in b])
        inertia = np.array([x["inertia"] for x in b])
        angular_velocity = np.array([x["angular_velocity"] for x in b])
        angular_momentum = np.empty((n, 3))
        for k in range(n):
            r = matrix_from_quaternion(quaternion[k])
            angular_momentum[k] = r @ (inertia[k] * (r.T @ angular_velocity[k]))
        bodies = S.Bodies(
            position=np.array([x["position"] for x in b]),
            quaternion=quaternion,
            velocity=np.array([x["velocity"] for x in b]),
            angular_momentum=angular_momentum,
            angular_velocity=angular_velocity,
            mass=np.array([x["mass"] for x in b]),
            principal_inertia=inertia,
            template=np.array([x["template"] for x in b], dtype=np.int64),
            first_sphere=first_sphere,
            force=np.zeros((n, 3)),
            torque=np.zeros((n, 3)),
            translation_loss=np.zeros(n),
            rotation_loss=np.zeros(n),
            displacement_sq=np.zeros(n),
        )
        m = int(first_sphere[-1])
        spheres = S.Spheres(
            body=np.repeat(np.arange(n, dtype=np.int64), counts),
            offset=np.concatenate([x["offsets"] for x in b]),
            radius=np.concatenate([x["radii"] for x in b]),
            position=np.zeros((m, 3)),
            velocity=np.zeros((m, 3)),
            position_at_rebuild=np.zeros((m, 3)),
            normal_stiffness=np.repeat([x["kn"] for x in b], counts).astype(np.float64),
            shear_stiffness=np.repeat([x["ks"] for x in b], counts).astype(np.float64),
            friction=np.repeat([x["friction"] for x in b], counts).astype(np.float64),
        )
        w = self._walls
        nw = len(w)

        def column(key, shape=()):
            return np.array([x[key] for x in w], dtype=np.float64).reshape((nw, *shape))

        walls = S.Walls(
            centre=column("centre", (3,)),
            axis_u=column("axis_u", (3,)),
            axis_v=column("axis_v", (3,)),
            half_u=column("half_u"),
            half_v=column("half_v"),
            normal=column("normal", (3,)),
            velocity=column("velocity", (3,)),
            normal_stiffness=column("kn"),
            shear_stiffness=column("ks"),
            friction=column("friction"),
            force=np.zeros((nw, 3)),
            moment=np.zeros((nw, 3)),
            work=np.zeros(nw),
            travel_since_rebuild=np.zeros(nw),
        )
        return bodies, spheres, walls
