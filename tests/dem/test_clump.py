"""Clump mass properties against closed forms and independent 1-D quadratures.

Union of spheres on a common axis is a solid of revolution: the slice at height z is a disc of
radius rho(z) with rho^2 = max_i (r_i^2 - (z - z_i)^2), so with scipy's quad
V = int pi rho^2 dz, z_c = int z pi rho^2 dz / V, axial I_zz = int pi/2 rho^4 dz and transverse
I_xx = int (pi/4 rho^4 + pi rho^2 (z - z_c)^2) dz (unit density).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from rockshear.dem.clump import (
    ClumpTemplate,
    _union_on_grid,
    lens_union_volume,
    pfc_clump_density,
    scale_clump,
    sum_of_spheres_properties,
    union_mass_properties,
)

REL = 1e-3


def sphere_volume(r):
    return 4.0 / 3.0 * math.pi * r**3


def axial_union(z_centres, radii):
    """Solid-of-revolution reference for spheres centred on the z axis: V, z_c, I_zz, I_xx."""

    def rho2(z):
        return max(0.0, *(r * r - (z - zi) ** 2 for zi, r in zip(z_centres, radii, strict=True)))

    # Breakpoints: the poles and the plane where two slice radii are equal.
    points = [zi + s * r for zi, r in zip(z_centres, radii, strict=True) for s in (-1, 1)]
    (z1, z2), (r1, r2) = z_centres[:2], radii[:2]
    points.append(0.5 * (z1 + z2) + (r1 * r1 - r2 * r2) / (2.0 * (z2 - z1)))
    lo, hi = min(points), max(points)

    def integral(f):
        return quad(f, lo, hi, points=points, epsabs=1e-13, epsrel=1e-10, limit=200)[0]

    volume = integral(lambda z: math.pi * rho2(z))
    zc = integral(lambda z: z * math.pi * rho2(z)) / volume
    izz = integral(lambda z: 0.5 * math.pi * rho2(z) ** 2)
    ixx = integral(lambda z: 0.25 * math.pi * rho2(z) ** 2 + math.pi * rho2(z) * (z - zc) ** 2)
    return volume, zc, izz, ixx


def test_single_sphere_takes_the_closed_form_with_the_centroid_exactly_at_its_centre():
    r, centre = 0.7, np.array([0.3, -1.2, 2.0])
    props = union_mass_properties(centre[None, :], [r])
    volume = sphere_volume(r)
    assert props.convergence == 0.0  # no grid
    assert props.volume == pytest.approx(volume, rel=1e-15)
    assert np.array_equal(props.centroid, centre)
    np.testing.assert_allclose(props.principal_moments, 0.4 * volume * r**2, rtol=1e-15)
    # so a one-member clump has its sphere exactly at the centroid (the engine's single-sphere
    # pass needs a zero offset, not one of 1e-19 m)
    scaled = scale_clump(ClumpTemplate("ball", centre[None, :], [r]), 1e-5, 2650.0)
    assert not np.any(scaled.offsets)


def test_grid_integration_of_a_lone_sphere_converges_to_the_closed_form():
    # the grid path (used for every multi-sphere union) on the shape it must get right
    r = 0.7
    volume, centroid, inertia = _union_on_grid(np.zeros((1, 3)), np.array([r]), 512)
    assert volume == pytest.approx(sphere_volume(r), rel=REL)
    np.testing.assert_allclose(centroid, 0.0, atol=REL * r)
    np.testing.assert_allclose(np.diag(inertia), 0.4 * sphere_volume(r) * r**2, rtol=REL)


def test_disjoint_spheres_follow_parallel_axis_theorem():
    radii = np.array([1.0, 0.5])
    centres = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    props = union_mass_properties(centres, radii)
    v = sphere_volume(radii)
    xc = v[1] * 3.0 / v.sum()
    own = np.sum(0.4 * v * radii**2)
    transverse = own + v[0] * xc**2 + v[1] * (3.0 - xc) ** 2  # I_yy = I_zz
    assert props.volume == pytest.approx(v.sum(), rel=REL)
    assert props.centroid[0] == pytest.approx(xc, rel=REL)
    np.testing.assert_allclose(np.diag(props.inertia_tensor), [own, transverse, transverse], REL)


def test_lens_union_volume_closed_form_limits():
    r1, r2 = 1.0, 0.6
    # Touching spheres: no lens; coincident equal spheres: one sphere.
    assert lens_union_volume(r1, r2, r1 + r2) == pytest.approx(
        sphere_volume(r1) + sphere_volume(r2)
    )
    assert lens_union_volume(r1, r1, 0.0) == pytest.approx(sphere_volume(r1))
    # The formula is continuous at both ends of the overlap range (lens -> 0, lens -> V2).
    eps = 1e-9
    assert lens_union_volume(r1, r2, r1 + r2 - eps) == pytest.approx(
        sphere_volume(r1) + sphere_volume(r2), rel=1e-8
    )
    assert lens_union_volume(r1, r2, r1 - r2 + eps) == pytest.approx(sphere_volume(r1), rel=1e-8)


def test_overlapping_spheres_volume_matches_lens_formula():
    r1, r2, d = 1.0, 0.6, 0.9
    props = union_mass_properties([[0, 0, 0], [d, 0, 0]], [r1, r2])
    assert props.volume == pytest.approx(lens_union_volume(r1, r2, d), rel=REL)


def test_equal_overlapping_spheres_axial_moment_matches_cap_closed_form():
    # Union of equal spheres at z = -+a: I_zz = 2 (8 pi r^5 / 15) - 2 I_cap, the lens being two
    # caps, I_cap = int_a^r pi/2 (r^2 - u^2)^2 du.
    r, a = 1.0, 0.35

    def antiderivative(u):
        return 0.5 * math.pi * (r**4 * u - 2.0 * r**2 * u**3 / 3.0 + u**5 / 5.0)

    izz_closed = 2.0 * 8.0 * math.pi * r**5 / 15.0 - 2.0 * (antiderivative(r) - antiderivative(a))
    volume, _, izz_quad, ixx_quad = axial_union([-a, a], [r, r])
    assert izz_quad == pytest.approx(izz_closed, rel=1e-9)  # the quadrature reference is sound

    props = union_mass_properties([[0, 0, -a], [0, 0, a]], [r, r])
    assert props.volume == pytest.approx(volume, rel=REL)
    assert props.inertia_tensor[2, 2] == pytest.approx(izz_closed, rel=REL)
    assert props.inertia_tensor[0, 0] == pytest.approx(ixx_quad, rel=REL)
    assert props.inertia_tensor[1, 1] == pytest.approx(ixx_quad, rel=REL)


def test_unequal_overlapping_spheres_centroid_matches_solid_of_revolution():
    z, radii = [0.0, 1.1], [1.0, 0.55]
    volume, zc, izz, ixx = axial_union(z, radii)
    props = union_mass_properties([[0, 0, z[0]], [0, 0, z[1]]], radii)
    assert props.centroid[2] == pytest.approx(zc, abs=REL * radii[0])
    np.testing.assert_allclose(props.centroid[:2], 0.0, atol=REL * radii[0])
    np.testing.assert_allclose(np.diag(props.inertia_tensor), [ixx, ixx, izz], rtol=REL)


def test_rod_principal_axes_are_right_handed_columns_along_the_rod():
    direction = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    centres = np.outer([-0.8, 0.0, 0.8], direction) + [0.2, -0.1, 0.5]
    props = union_mass_properties(centres, [0.5, 0.5, 0.5])
    axes = props.principal_axes
    assert np.linalg.det(axes) == pytest.approx(1.0)
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-12)
    # Smallest moment about the rod's own axis, and the columns diagonalise the tensor.
    assert abs(axes[:, 0] @ direction) == pytest.approx(1.0, abs=1e-4)
    np.testing.assert_allclose(
        axes @ np.diag(props.principal_moments) @ axes.T, props.inertia_tensor, atol=1e-12
    )
    assert np.all(np.diff(props.principal_moments) >= 0.0)


def test_principal_moments_are_invariant_under_rigid_motion():
    centres = np.array([[0.0, 0.0, 0.0], [0.9, 0.1, 0.0], [0.3, 0.8, 0.4]])
    radii = np.array([0.7, 0.5, 0.45])
    angle = 0.7
    rotation = np.array(
        [
            [math.cos(angle), -math.sin(angle), 0.0],
            [math.sin(angle), math.cos(angle), 0.0],
            [0, 0, 1],
        ]
    )
    base = union_mass_properties(centres, radii)
    moved = union_mass_properties(centres @ rotation.T + [5.0, -2.0, 1.0], radii)
    assert moved.volume == pytest.approx(base.volume, rel=REL)
    np.testing.assert_allclose(moved.principal_moments, base.principal_moments, rtol=REL)
    np.testing.assert_allclose(
        moved.centroid, rotation @ base.centroid + [5.0, -2.0, 1.0], atol=REL
    )


def test_legacy_sum_of_spheres_double_counts_overlap():
    centres, radii = [[0, 0, 0], [0.9, 0, 0]], [1.0, 0.6]
    union = union_mass_properties(centres, radii)
    legacy = sum_of_spheres_properties(centres, radii)
    assert legacy.volume == pytest.approx(sphere_volume(1.0) + sphere_volume(0.6))
    assert legacy.volume > union.volume * (1.0 + 10 * REL)
    assert legacy.convergence == 0.0
    rho_b = 2650.0
    rho_clump = pfc_clump_density(union.volume, legacy.volume, rho_b)
    assert rho_clump == pytest.approx(rho_b * union.volume / legacy.volume)
    assert rho_clump * legacy.volume == pytest.approx(rho_b * union.volume)  # mass preserved


def test_legacy_and_union_agree_for_disjoint_spheres():
    centres, radii = [[0, 0, 0], [2.0, 1.0, 0], [0, 0, 1.7]], [0.9, 0.6, 0.5]
    union = union_mass_properties(centres, radii)
    legacy = sum_of_spheres_properties(centres, radii)
    assert union.volume == pytest.approx(legacy.volume, rel=REL)
    np.testing.assert_allclose(union.centroid, legacy.centroid, atol=REL)
    np.testing.assert_allclose(union.principal_moments, legacy.principal_moments, rtol=REL)


def test_scale_clump_mass_and_fifth_power_inertia():
    template = ClumpTemplate("pair", np.array([[0, 0, 0], [0.9, 0.2, 0]]), np.array([1.0, 0.6]))
    props = union_mass_properties(template.centres, template.radii)
    density = 2650.0
    one = scale_clump(template, props.volume, density, props)
    two = scale_clump(template, 8.0 * props.volume, density, props)
    assert one.scale == pytest.approx(1.0)
    assert two.scale == pytest.approx(2.0)
    assert two.mass == pytest.approx(density * 8.0 * props.volume)
    np.testing.assert_allclose(two.principal_inertia, 32.0 * one.principal_inertia, rtol=1e-12)
    np.testing.assert_allclose(two.radii, 2.0 * template.radii)
    assert two.legacy_mass == pytest.approx(two.mass)
    # Overlap counted twice puts extra mass far out: legacy inertia is not the union's.
    assert not np.allclose(two.legacy_principal_inertia, two.principal_inertia, rtol=REL)


def test_scaled_offsets_sit_in_the_principal_body_frame():
    template = ClumpTemplate(
        "flat",
        np.array([[0, 0, 0], [0.8, 0.3, 0.1], [0.2, 0.9, -0.2], [-0.5, 0.4, 0.6]]),
        np.array([0.6, 0.5, 0.45, 0.4]),
    )
    density, target = 2700.0, 3.0e-6  # a ~18 mm rock fragment
    clump = scale_clump(template, target, density)
    body = union_mass_properties(clump.offsets, clump.radii)
    size = clump.radii.max()
    assert body.volume == pytest.approx(target, rel=REL)
    np.testing.assert_allclose(body.centroid, 0.0, atol=REL * size)
    expected = np.diag(clump.principal_inertia / density)
    np.testing.assert_allclose(body.inertia_tensor, expected, atol=REL * expected.max())
    rotation = clump.template_to_body
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)


@pytest.mark.parametrize(
    ("centres", "radii", "field"),
    [
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0.5, 0.4, -0.1], "radii must be positive"),
        ([[0, 0, 0], [np.nan, 0, 0]], [0.5, 0.4], "centres must be finite"),
        ([[0, 0, 0], [1, 0, 0]], [0.5, np.inf], "radii must be finite"),
        ([0.0, 0.0, 0.0], [0.5], "centres must have shape"),
        ([[0, 0, 0], [1, 0, 0]], [0.5], "radii must have shape"),
        (np.zeros((0, 3)), np.zeros(0), "centres must hold at least one member"),
    ],
)
def test_invalid_template_names_the_field(centres, radii, field):
    with pytest.raises(ValueError, match=f"clump template 'flat': {field}"):
        ClumpTemplate("flat", centres, radii)
    with pytest.raises(ValueError, match=field):
        union_mass_properties(centres, radii)


def test_negative_radius_message_names_member():
    with pytest.raises(ValueError, match=r"radii must be positive, got -0\.1 at member 2"):
        ClumpTemplate("flat", np.zeros((3, 3)), [0.5, 0.4, -0.1])


@pytest.mark.parametrize(
    ("target", "density", "field"),
    [(0.0, 2650.0, "target_volume"), (-1.0, 2650.0, "target_volume"), (1.0, 0.0, "density")],
)
def test_scale_clump_rejects_non_positive_inputs(target, density, field):
    template = ClumpTemplate("ball", np.zeros((1, 3)), np.ones(1))
    with pytest.raises(ValueError, match=field):
        scale_clump(template, target, density)


def test_template_is_frozen_and_stored_as_float64():
    template = ClumpTemplate("ball", [[0, 0, 0]], [1])
    assert template.centres.dtype == np.float64 and template.radii.dtype == np.float64
    with pytest.raises(ValueError):
        template.radii[0] = 2.0  # read-only storage keeps the frozen template frozen


@pytest.mark.parametrize("tolerance", [1e-3, 1e-5])
def test_reported_convergence_is_within_tolerance(tolerance):
    props = union_mass_properties(
        [[0, 0, 0], [0.9, 0, 0], [0.4, 0.7, 0]], [1.0, 0.6, 0.5], tolerance
    )
    assert 0.0 < props.convergence <= tolerance
