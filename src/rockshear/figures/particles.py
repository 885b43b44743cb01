"""Figures of the particles: clump templates, the specimen in the box, layers, displacement
vectors and force chains. Each function takes datasets and returns a matplotlib Figure.

Side views look along +x (from the x = 0 wall), so the shear in +y runs left to right.
"""

import matplotlib as mpl
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from ..analysis import geometry

MM = 1e3  # m -> mm
# cividis rises monotonically in lightness: its colours stay apart when printed in grey
PALETTE = mpl.colormaps["cividis"]
LIGHT = np.array([-0.4, -0.6, 0.7]) / np.linalg.norm([-0.4, -0.6, 0.7])


def _sphere_faces(centres, radii, n_around=14, n_up=8):
    """Quads (n, 4, 3) approximating each sphere, with their outward unit normals (n, 3)."""
    azimuth = np.linspace(0.0, 2.0 * np.pi, n_around + 1)
    polar = np.linspace(0.0, np.pi, n_up + 1)
    a, p = np.meshgrid(azimuth, polar)
    unit = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1)
    quad = np.stack([unit[:-1, :-1], unit[:-1, 1:], unit[1:, 1:], unit[1:, :-1]], axis=2)
    quad = quad.reshape(-1, 4, 3)
    normals = quad.mean(axis=1)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    faces = centres[:, None, None] + radii[:, None, None, None] * quad[None]
    return faces.reshape(-1, 4, 3), np.tile(normals, (len(centres), 1))


def _draw_spheres(ax, centres, radii, colour, zorder=2):
    """Spheres as one shaded polygon collection (sorted by depth together); ``colour``: a
    grey level in 0..1 (one, or one per sphere) or RGB rows (n, 3)."""
    faces, normals = _sphere_faces(centres, radii)
    shade = 0.45 + 0.55 * np.clip(normals @ LIGHT, 0.0, 1.0)
    colour = np.asarray(colour, dtype=float)
    rgb = colour[..., :3] if colour.ndim == 2 else np.repeat(colour[..., None], 3, axis=-1)
    rgb = np.broadcast_to(rgb, (len(centres), 3))
    per_face = np.repeat(rgb, len(faces) // len(centres), axis=0)
    ax.add_collection3d(
        Poly3DCollection(
            faces,
            facecolors=np.clip(per_face * shade[:, None], 0.0, 1.0),
            edgecolors="none",
            zorder=zorder,
        )
    )
    return faces


def _equal_3d(ax, points, labels=("x", "y", "z"), unit="mm"):
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max()
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel(f"{labels[0]} ({unit})")
    ax.set_ylabel(f"{labels[1]} ({unit})")
    ax.set_zlabel(f"{labels[2]} ({unit})")


def _side_box(ax, run, snapshot):
    """The box walls projected on the y-z plane, in mm (the side walls' rectangles show the
    lower box and the shifted upper box; the wings are the lines at the shear plane)."""
    try:
        walls = geometry.box_outline(run, snapshot)
    except ValueError:
        return  # the run names no reachable box geometry: draw the particles alone
    for corners in walls.values():
        yz = MM * corners[[0, 1, 2, 3, 0]][:, 1:]
        ax.plot(yz[:, 0], yz[:, 1], color="black", lw=1.2, solid_capstyle="butt", zorder=3)


def _side_axes(ax, title):
    ax.set_aspect("equal")
    ax.set_xlabel("y, shear direction (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_title(title, fontsize=10)


def snapshot_panels(run, strains):
    """The snapshots to show for the requested shear ``strains``, each once.

    Returns (panels, missing): panels are (snapshot index, strain reached, exact) in the
    order first requested, a snapshot nearest to several requests appearing once; missing
    are the requested strains the run has no snapshot for (the nearest one stands in).
    """
    panels, missing = [], []
    for (k, reached, exact), requested in zip(
        geometry.nearest_snapshots(run, strains), strains, strict=True
    ):
        exact = exact or abs(requested - reached) < 1e-3
        if not exact:
            missing.append(requested)
        known = [n for n, panel in enumerate(panels) if panel[0] == k]
        if known:
            n = known[0]
            panels[n] = (k, reached, panels[n][2] or exact)
        else:
            panels.append((k, reached, exact))
    return panels, missing


def _strain_title(reached, exact):
    return f"shear strain {100 * reached:.1f} %" + ("" if exact else " (nearest snapshot)")


def _missing_note(fig, missing):
    """Say once which requested strains the run has no snapshot for."""
    if missing:
        listed = ", ".join(f"{100 * s:.1f} %" for s in missing)
        fig.suptitle(
            f"no snapshot at {listed} in this run: the nearest snapshot is shown", fontsize=9
        )


def fig07_clump_templates(specimen):
    """The clump templates in 3D, one panel each, all to the same scale (template units)."""
    names = [str(n) for n in specimen["template_name"].values]
    owner = specimen["member_template"].values
    centres, radii = specimen["member_centre"].values, specimen["member_radius"].values
    reach = float(np.max(np.abs(centres) + radii[:, None]))
    fig = Figure(figsize=(3.0 * len(names), 3.6))
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.06, top=0.84, wspace=0.12)
    for k, name in enumerate(names):
        ax = fig.add_subplot(1, len(names), k + 1, projection="3d")
        mine = owner == k
        _draw_spheres(ax, centres[mine], radii[mine], 0.75)
        _equal_3d(ax, np.array([[-reach] * 3, [reach] * 3]), unit="t.u.")
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(3))
            axis.label.set_size(8)
        ax.tick_params(labelsize=7, pad=0)
        ax.set_title(name)
    fig.suptitle(
        "clump templates (t.u.: template units; each clump is scaled to its parent)", fontsize=10
    )
    return fig


def fig08_specimen_in_box(run):
    """The specimen in the box at snapshot 0, spheres shaded by their parent diameter."""
    centres = MM * geometry.sphere_centres(run, 0)
    body = run["sphere_body"].values
    d = run["parent_diameter"].values
    size = mpl.colors.Normalize(MM * d.min(), MM * d.max() + 1e-9)
    colour = PALETTE(size(MM * d))[:, :3]
    fig = Figure(figsize=(7.5, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    points = np.empty((0, 3))
    try:
        walls = geometry.box_outline(run, 0)
        edges = [MM * c[[0, 1, 2, 3, 0]] for c in walls.values()]
        # behind the spheres: the box frames the specimen without hiding it
        ax.add_collection3d(Line3DCollection(edges, colors="0.3", linewidths=0.7, zorder=1))
        points = np.concatenate(edges)
    except ValueError:
        pass  # the run names no reachable box geometry
    faces = _draw_spheres(ax, centres, MM * run["sphere_radius"].values, colour[body], zorder=2)
    points = np.concatenate([points, faces.reshape(-1, 3)])
    fig.colorbar(
        ScalarMappable(size, PALETTE), ax=ax, shrink=0.6, label="parent sphere diameter (mm)"
    )
    _equal_3d(ax, points)
    ax.view_init(elev=22, azim=-55)
    ax.set_title(
        f"specimen {run.attrs.get('specimen_gradation', '')} in the box: "
        f"{len(d)} clumps, parent d = {MM * d.min():.0f}-{MM * d.max():.0f} mm",
        fontsize=10,
    )
    return fig


def _layer_colours(n_layers):
    """RGB (n, 3): one palette level per layer, each distinct in lightness; the levels are
    interleaved (dark and light halves alternate with height) so that neighbours contrast."""
    levels = np.linspace(0.0, 0.95, n_layers)
    half = (n_layers + 1) // 2
    order = np.empty(n_layers, dtype=int)
    order[0::2] = np.arange(half)
    order[1::2] = np.arange(half, n_layers)
    return PALETTE(levels[order])[:, :3]


def fig13_post_shear_layers(run):
    """The last snapshot seen from the x = 0 side, spheres coloured by their layer."""
    k = run.sizes["snapshot"] - 1
    centres = MM * geometry.sphere_centres(run, k)
    radii = MM * run["sphere_radius"].values
    layer = run["layer"].values[run["sphere_body"].values]
    n_layers = int(run["layer"].values.max()) + 1
    colour = _layer_colours(n_layers)[layer]
    order = np.argsort(-centres[:, 0])  # far spheres first: the nearer ones cover them
    circles = [Circle(centres[i, 1:], radii[i]) for i in order]
    fig = Figure(figsize=(7.5, 5), layout="constrained")
    ax = fig.add_subplot()
    ax.add_collection(
        PatchCollection(circles, facecolors=colour[order], edgecolors="black", lw=0.3)
    )
    _side_box(ax, run, k)
    ax.autoscale_view()
    reached = 100 * float(run["snapshot_shear_strain"].values[k])
    _side_axes(ax, f"layers after shearing to {reached:.1f} % (view along +x)")
    legend = [
        Patch(facecolor=g, edgecolor="black", label=f"layer {n}" + " (bottom)" * (n == 0))
        for n, g in reversed(list(enumerate(_layer_colours(n_layers))))
    ]
    ax.legend(handles=legend, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def _nice_length(value):
    """A round length (1, 2 or 5 times a power of ten) not above ``value``."""
    power = 10.0 ** np.floor(np.log10(value))
    return max(m * power for m in (1, 2, 5) if m * power <= value)


DISPLACEMENT_STRAINS = (0.015, 0.055, 0.11)  # the study's Fig. 14
FORCE_CHAIN_STRAINS = (0.0, 0.02, 0.06)  # the study's Fig. 15


def fig14_displacement_vectors(run, strains=None):
    """Clump displacements since shearing began (y-z arrows) at the snapshots nearest
    ``strains`` (default: the study's 1.5, 5.5, 11 %), each snapshot once; arrows magnified
    per panel, the key gives their scale."""
    chosen, missing = snapshot_panels(run, strains or DISPLACEMENT_STRAINS)
    fig = Figure(figsize=(4.2 * len(chosen), 4.0), layout="constrained")
    for n, (k, reached, exact) in enumerate(chosen):
        ax = fig.add_subplot(1, len(chosen), n + 1)
        y, z = (MM * run["body_position"].values[k][:, 1:]).T
        dy, dz = (MM * run["body_displacement"].values[k][:, 1:]).T
        longest = max(float(np.hypot(dy, dz).max()), 1e-6)
        scale = longest / (0.15 * np.ptp(y))  # mm of displacement per mm of drawing
        arrows = ax.quiver(
            y, z, dy, dz, angles="xy", scale_units="xy", scale=scale, width=0.006, color="black"
        )
        key = _nice_length(longest)
        _side_box(ax, run, k)
        bottom, top = ax.get_ylim()
        ax.set_ylim(bottom, top + 0.15 * (top - bottom))  # room for the key
        ax.quiverkey(arrows, 0.85, 0.93, key, f"{key:g} mm", labelpos="W", coordinates="axes")
        _side_axes(ax, _strain_title(reached, exact))
    _missing_note(fig, missing)
    return fig


def fig15_force_chains(run, strains=None):
    """Particle-particle contact forces in the y-z plane: a segment between the two clump
    centroids per contact, width proportional to the normal force (same scale in all panels),
    at the snapshots nearest ``strains`` (default: the study's 0, 2, 6 %), each once."""
    chosen, missing = snapshot_panels(run, strains or FORCE_CHAIN_STRAINS)
    picked = [geometry.particle_contacts(geometry.contacts_at(run, k)) for k, _, _ in chosen]
    largest = max(float(c["contact_normal_force"].max()) for c in picked if c.sizes["contact"])
    fig = Figure(figsize=(4.2 * len(chosen), 3.7), layout="constrained")
    for n, ((k, reached, exact), contacts) in enumerate(zip(chosen, picked, strict=True)):
        ax = fig.add_subplot(1, len(chosen), n + 1)
        centroid = MM * run["body_position"].values[k][:, 1:]
        force = contacts["contact_normal_force"].values
        order = np.argsort(force)  # strong chains drawn on top
        ends = np.stack(
            [
                centroid[contacts["contact_body1"].values[order]],
                centroid[contacts["contact_body2"].values[order]],
            ],
            axis=1,
        )
        ax.add_collection(
            LineCollection(ends, linewidths=0.2 + 4.0 * force[order] / largest, colors="black")
        )
        _side_box(ax, run, k)
        ax.autoscale_view()
        _side_axes(ax, _strain_title(reached, exact))
    handles = [
        Line2D([], [], color="black", lw=0.2 + 4.0 * f, label=f"{f * largest:.0f} N")
        for f in (0.25, 0.5, 1.0)
    ]
    fig.legend(handles=handles, title="normal force", loc="outside right center", fontsize=8)
    _missing_note(fig, missing)
    return fig
