"""Member spheres, contacts and the box placed from a run file alone; the ParaView export and
the particle figures built on them.

The session's tiny run (tests/tiny_campaign.py, four snapshots) serves all tests.
"""

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure

from rockshear.analysis import geometry
from rockshear.export.vtk import export_vtk, read_polydata, spheres_polydata
from rockshear.figures import particles


@pytest.fixture(scope="module")
def run(tiny_run_file):
    with xr.open_dataset(tiny_run_file) as ds:
        return ds.load()


@pytest.fixture(scope="module")
def specimen(tiny_specimen_file):
    with xr.open_dataset(tiny_specimen_file) as ds:
        return ds.load()


# --- geometry -------------------------------------------------------------------------------


def test_rotate_quarter_turn_about_z_takes_x_to_y_and_y_to_minus_x():
    q = [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]  # (w, x, y, z): 90 degrees about z
    rotated = geometry.rotate(q, np.eye(3))
    np.testing.assert_allclose(rotated, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-15)
    # quaternions broadcast against vectors: one per row
    both = geometry.rotate([q, [1.0, 0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(both, [[0, 1, 0], [1, 0, 0]], atol=1e-15)


def _contacts_lie_on_member_spheres(run, snapshot, centres):
    """For every contact: is its point within a radius of a member sphere of body 1 (and of
    body 2 for particle-particle contacts)?"""
    contacts = geometry.contacts_at(run, snapshot)
    point = contacts["contact_point"].values
    radius, owner = run["sphere_radius"].values, run["sphere_body"].values
    # contact points date from the last force evaluation, one step before the poses: allow
    # a few steps of travel at the shear velocity (microns; a misplaced sphere is off by mm)
    lag = 10.0 * run.attrs["shear_velocity"] * run.attrs["time_step"]  # m
    reach = (1.0 + 1e-6) * radius + lag
    ok = []
    for name in ("contact_body1", "contact_body2"):
        body = contacts[name].values
        distance = np.linalg.norm(point[:, None] - centres[None], axis=2)
        near = (distance <= reach[None]) & (owner[None] == body[:, None])
        ok.append(near.any(axis=1) | (body < 0))  # wall partners have no spheres
    return ok[0] & ok[1]


def test_every_contact_point_lies_on_a_member_sphere_of_both_bodies(run):
    for k in range(run.sizes["snapshot"]):
        assert geometry.contacts_at(run, k).sizes["contact"] > 0
        assert _contacts_lie_on_member_spheres(run, k, geometry.sphere_centres(run, k)).all()


def test_conjugate_quaternions_misplace_the_spheres_off_their_contacts(run):
    # the check above is sharp: rotating world -> principal instead fails it
    k = run.sizes["snapshot"] - 1
    conjugate = run.copy()
    conjugate["body_quaternion"] = run["body_quaternion"] * np.array([1.0, -1.0, -1.0, -1.0])
    placed = _contacts_lie_on_member_spheres(run, k, geometry.sphere_centres(conjugate, k))
    assert placed.mean() < 0.5  # about a quarter survive: spheres near their clump centroid


def test_contacts_of_all_snapshots_partition_the_contact_list(run):
    counts = [geometry.contacts_at(run, k).sizes["contact"] for k in range(run.sizes["snapshot"])]
    assert counts == list(run["snapshot_contact_count"].values)
    assert sum(counts) == run.sizes["contact"]


def test_member_spheres_stay_inside_the_side_walls_and_above_the_bottom(run):
    box = geometry.box_dimensions(run)
    for k in range(run.sizes["snapshot"]):
        c, r = geometry.sphere_centres(run, k), run["sphere_radius"].values
        overlap = 0.05 * r  # soft walls: small overlaps only
        assert (c[:, 0] - r > -overlap).all() and (c[:, 0] + r < box["length"] + overlap).all()
        assert (c[:, 2] - r > -overlap).all()


def test_upper_box_and_top_plate_move_by_the_shear_displacement_lower_box_stays(run):
    box = geometry.box_dimensions(run)
    k = run.sizes["snapshot"] - 1
    delta = float(run["snapshot_shear_strain"][k]) * box["width"]
    before, after = geometry.box_outline(run, 0), geometry.box_outline(run, k)
    for name in before:
        shift = after[name][:, 1] - before[name][:, 1]
        moving = name.startswith("upper") or name == "top_plate"
        np.testing.assert_allclose(shift, delta if moving else 0.0, atol=1e-4 * box["width"])
    assert after["lower_wing"][:, 2] == pytest.approx(0.5 * box["height"])  # the shear plane


def test_box_geometry_comes_from_the_run_and_missing_everywhere_is_a_clear_error(run):
    assert geometry.box_dimensions(run)["width"] == pytest.approx(0.10)
    # the box comes from the run alone: a run without it is refused, naming the key
    config = json.loads(run.attrs["config"])
    config.pop("box")
    lost = run.copy()
    lost.attrs = {**run.attrs, "config": json.dumps(config)}
    with pytest.raises(ValueError, match="specimen.box"):
        geometry.box_dimensions(lost)


# --- ParaView export ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def vtk_dir(tiny_run_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("vtk")
    return out, export_vtk(tiny_run_file, out)


def _piece(path):
    """(piece counts, {name: array}) with the points as "Points"; cell data under
    "cell:<name>"."""
    vtp = read_polydata(path)
    arrays = {"Points": vtp["points"], **vtp["point_data"]}
    arrays.update({f"cell:{name}": values for name, values in vtp["cell_data"].items()})
    return vtp["counts"], arrays


def test_vtk_files_hold_their_arrays_as_appended_raw_binary(run, vtk_dir, tmp_path):
    out, _ = vtk_dir
    data = (out / "spheres_0000.vtp").read_bytes()
    header = data.partition(b'<AppendedData encoding="raw">')[0].decode()
    assert 'header_type="UInt64"' in header and 'format="ascii"' not in header
    assert header.count('format="appended"') == header.count("<DataArray")
    root = ET.fromstring(header + "</VTKFile>")  # the header alone is well-formed XML
    assert root.get("type") == "PolyData"
    # the readable form holds the same numbers
    (tmp_path / "a.vtp").write_bytes(spheres_polydata(run, 0, encoding="ascii"))
    _, ascii_arrays = _piece(tmp_path / "a.vtp")
    _, binary_arrays = _piece(out / "spheres_0000.vtp")
    assert set(ascii_arrays) == set(binary_arrays)
    for name, values in binary_arrays.items():
        np.testing.assert_allclose(ascii_arrays[name], values, rtol=1e-8, err_msg=name)


def test_vtk_spheres_have_one_point_per_member_sphere_with_its_radius(run, vtk_dir):
    out, _ = vtk_dir
    for k in range(run.sizes["snapshot"]):
        piece, arrays = _piece(out / f"spheres_{k:04d}.vtp")
        n = run.sizes["sphere"]
        assert piece["NumberOfPoints"] == n and piece["NumberOfVerts"] == n
        np.testing.assert_allclose(arrays["radius"], run["sphere_radius"].values, rtol=1e-12)
        np.testing.assert_allclose(arrays["Points"], geometry.sphere_centres(run, k), rtol=1e-12)
        assert arrays["displacement"].shape == (n, 3)
        assert {"body_id", "layer"} <= set(arrays)


def test_vtk_spheres_carry_their_clump_orientation_and_velocity_when_snapshotted(run, vtk_dir):
    out, _ = vtk_dir
    _, arrays = _piece(out / "spheres_0001.vtp")
    body = run["sphere_body"].values
    np.testing.assert_array_equal(arrays["orientation"], run["body_quaternion"].values[1][body])
    np.testing.assert_allclose(np.linalg.norm(arrays["major_axis"], axis=1), 1.0, rtol=1e-12)
    # each member sphere carries its clump's snapshotted velocity
    np.testing.assert_array_equal(arrays["velocity"], run["body_velocity"].values[1][body])
    older = run.drop_vars("body_velocity")  # files written before snapshots held velocities
    path = out.parent / "no_velocity.vtp"
    path.write_bytes(spheres_polydata(older, 1))
    _, without = _piece(path)
    assert "velocity" not in without


def test_vtk_force_lines_are_the_particle_particle_contacts(run, vtk_dir):
    out, _ = vtk_dir
    for k in range(run.sizes["snapshot"]):
        piece, arrays = _piece(out / f"contacts_{k:04d}.vtp")
        pairs = geometry.particle_contacts(geometry.contacts_at(run, k))
        n = pairs.sizes["contact"]
        assert piece["NumberOfLines"] == n and piece["NumberOfPoints"] == 2 * n
        force = pairs["contact_normal_force"].values
        np.testing.assert_allclose(arrays["normal_force"], np.repeat(force, 2), rtol=1e-12)
        np.testing.assert_allclose(arrays["cell:normal_force"], force, rtol=1e-12)
        assert arrays["cell:force"].shape == (n, 3)
        # each line joins the centroids of its two bodies
        ends = arrays["Points"].reshape(n, 2, 3)
        centroid = run["body_position"].values[k]
        np.testing.assert_allclose(ends[:, 0], centroid[pairs["contact_body1"].values])
        np.testing.assert_allclose(ends[:, 1], centroid[pairs["contact_body2"].values])
    piece, _ = _piece(out / "box_0000.vtp")
    assert piece["NumberOfPolys"] == 12


def test_pvd_collections_list_every_snapshot_at_its_shear_strain(run, vtk_dir):
    out, written = vtk_dir
    for kind in ("spheres", "contacts", "box"):
        sets = ET.parse(out / f"{kind}.pvd").getroot().findall("Collection/DataSet")
        assert [s.get("file") for s in sets] == [
            f"{kind}_{k:04d}.vtp" for k in range(run.sizes["snapshot"])
        ]
        steps = [float(s.get("timestep")) for s in sets]
        np.testing.assert_allclose(steps, run["snapshot_shear_strain"].values, rtol=1e-8)
        assert all((out / s.get("file")).is_file() for s in sets)
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in written)  # no temps


def test_cli_export_vtk_of_a_missing_run_names_the_file(tmp_path):
    missing = tmp_path / "no_such_run.nc"
    result = subprocess.run(
        [sys.executable, "-m", "rockshear.cli", "export-vtk", str(missing)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert "no_such_run.nc" in result.stderr and "Traceback" not in result.stderr


# --- figures --------------------------------------------------------------------------------


# a unit in parentheses at the end of an axis label: "(mm)", "(kPa)", "(1)"; not "(eq. 3)"
UNIT = re.compile(r"\((?:mm|m|kPa|Pa|N|N/m|deg|degrees|%|1|s|m/s|kg|kg/m3|t\.u\.)\)$")


def test_the_unit_pattern_takes_units_not_equation_references():
    assert UNIT.search("z (mm)") and UNIT.search("shear stress (kPa)")
    assert not UNIT.search("shear stress (eq. 3)")
    assert not UNIT.search("shear stress (mm) at the peak")


def _labelled_with_units(fig):
    unit = UNIT
    for ax in fig.axes:
        labels = [ax.get_xlabel(), ax.get_ylabel()]
        if hasattr(ax, "_colorbar"):  # a colourbar labels its one axis
            labels = [label for label in labels if label]
        if hasattr(ax, "get_zlabel"):
            labels.append(ax.get_zlabel())
        assert all(unit.search(label) for label in labels), labels
    return True


@pytest.mark.parametrize(
    "make",
    [
        lambda run, specimen: particles.fig07_clump_templates(specimen),
        lambda run, specimen: particles.fig08_specimen_in_box(run),
        lambda run, specimen: particles.fig13_post_shear_layers(run),
        lambda run, specimen: particles.fig14_displacement_vectors(run),
        lambda run, specimen: particles.fig15_force_chains(run),
    ],
    ids=["fig07", "fig08", "fig13", "fig14", "fig15"],
)
def test_figures_are_figures_with_axes_labelled_in_units(make, run, specimen):
    fig = make(run, specimen)
    assert isinstance(fig, Figure) and fig.axes
    assert _labelled_with_units(fig)


def test_displacement_panels_say_once_when_a_strain_was_not_snapshotted(run):
    fig = particles.fig14_displacement_vectors(run, strains=(0.015, 0.11, 0.2))
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == 2  # 11 % and 20 % both fall on the last snapshot: one panel
    assert "1.5 %" in titles[0] and "nearest" not in titles[0]
    assert "6.0 %" in titles[1] and "nearest snapshot" in titles[1]
    note = fig.get_suptitle()
    assert "11.0 %" in note and "20.0 %" in note and note.count("no snapshot") == 1
    exact = particles.fig15_force_chains(run, strains=(0.0, 0.02))
    assert len(exact.axes) == 2 and exact.get_suptitle() == ""


def test_specimen_figure_has_a_size_colourbar_and_box_lines_behind_the_spheres(run):
    fig = particles.fig08_specimen_in_box(run)
    assert any("diameter (mm)" in ax.get_ylabel() for ax in fig.axes)
    scene = fig.axes[0]
    lines = [c for c in scene.collections if type(c).__name__ == "Line3DCollection"]
    spheres = [c for c in scene.collections if type(c).__name__ == "Poly3DCollection"]
    assert lines and spheres
    assert max(c.get_zorder() for c in lines) < min(c.get_zorder() for c in spheres)


def test_layer_colours_differ_in_grey_from_every_other_layer():
    grey = particles._layer_colours(6) @ [0.299, 0.587, 0.114]
    gaps = np.abs(grey[:, None] - grey[None, :])[~np.eye(6, dtype=bool)]
    assert gaps.min() > 0.05
    assert np.all(np.abs(np.diff(grey)) > 0.2)  # neighbouring layers contrast strongly


def test_paraview_script_uses_the_files_and_arrays_the_export_writes(run, vtk_dir):
    script = Path(__file__).resolve().parents[2] / "examples" / "paraview_snapshot.py"
    source = script.read_text()
    compile(source, str(script), "exec")  # pvpython's own Python runs it: check it parses
    out, _ = vtk_dir
    _, spheres = _piece(out / "spheres_0000.vtp")
    _, contacts = _piece(out / "contacts_0000.vtp")
    for name in re.findall(r'"POINTS", "(\w+)"', source):
        if name != "No":
            assert name in spheres or name in contacts, name
    for collection_file in re.findall(r'"(\w+\.pvd)"', source):
        assert (out / collection_file).is_file(), collection_file
    assert 'VaryRadius = "By Scalar"' in source and 'GlyphType="Sphere"' in source
