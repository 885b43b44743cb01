"""A run's snapshots as a ParaView series: VTK XML PolyData (.vtp) plus .pvd collections.

Written as plain ascii XML, so no vtk package is needed. Per snapshot k:

- ``spheres_k.vtp``: one point (with a vertex cell) per member sphere at its world centre;
  point data ``radius`` (m), ``body_id``, ``displacement`` (m, the clump's since shearing
  began) and ``layer``. In ParaView: Glyph, Sphere, scale by ``radius``, scale factor 2
  (the glyph sphere has radius 0.5).
- ``contacts_k.vtp``: the clump centroids as points (point data ``body_id``,
  ``displacement``, ``layer``) and one line per particle-particle contact between the two
  centroids; cell data ``normal_force`` (N) and ``force`` (N, on body 1). Tube filter,
  scale by ``normal_force``, draws the force chains.
- ``box_k.vtp``: the box walls as quads (lower box fixed, upper box and top plate shifted
  by the shear displacement); cell data ``moving`` (1: moves with the upper box).

``spheres.pvd``, ``contacts.pvd`` and ``box.pvd`` list the snapshots with timestep = the
shear strain reached. Each file is written to a temporary name and moved into place.
"""

import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from ..analysis import geometry
from ..store.files import write_text_atomically


def _vtk_type(dtype):
    if dtype.kind == "f":
        return "Float64"
    return f"{'UInt' if dtype.kind in 'ub' else 'Int'}{8 * dtype.itemsize}"


def _data_array(name, values):
    values = np.asarray(values)
    components = 1 if values.ndim == 1 else values.shape[1]
    kind = _vtk_type(values.dtype)
    fmt = "%.9g" if kind == "Float64" else "%d"
    text = " ".join(fmt % v for v in values.ravel())
    return (
        f'<DataArray type="{kind}" Name="{name}" NumberOfComponents="{components}" '
        f'format="ascii">\n{text}\n</DataArray>\n'
    )


def _cells(tag, connectivity, offsets):
    if len(offsets) == 0:
        return ""
    return (
        f"<{tag}>\n"
        + _data_array("connectivity", np.asarray(connectivity, np.int64))
        + _data_array("offsets", np.asarray(offsets, np.int64))
        + f"</{tag}>\n"
    )


def polydata(points, point_data=None, cell_data=None, verts=None, lines=None, polys=None):
    """VTK XML PolyData text. ``verts``/``lines``/``polys``: (n_cells, n_per_cell) point
    indices; cell data runs over verts, then lines, then polys (the VTK cell order)."""
    cells = {}
    for tag, cell in (("Verts", verts), ("Lines", lines), ("Polys", polys)):
        cell = np.zeros((0, 1), np.int64) if cell is None else np.asarray(cell, np.int64)
        cells[tag] = (cell.ravel(), cell.shape[1] * np.arange(1, len(cell) + 1))
    n = {tag: len(offsets) for tag, (_, offsets) in cells.items()}
    parts = [
        '<?xml version="1.0"?>\n'
        '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">\n<PolyData>\n'
        f'<Piece NumberOfPoints="{len(points)}" NumberOfVerts="{n["Verts"]}" '
        f'NumberOfLines="{n["Lines"]}" NumberOfStrips="0" NumberOfPolys="{n["Polys"]}">\n',
        "<PointData>\n",
        *(_data_array(k, v) for k, v in (point_data or {}).items()),
        "</PointData>\n<CellData>\n",
        *(_data_array(k, v) for k, v in (cell_data or {}).items()),
        "</CellData>\n<Points>\n",
        _data_array("Points", np.asarray(points, np.float64).reshape(-1, 3)),
        "</Points>\n",
        *(_cells(tag, *cells[tag]) for tag in ("Verts", "Lines", "Polys")),
        "</Piece>\n</PolyData>\n</VTKFile>\n",
    ]
    return "".join(parts)


def collection(files, timesteps):
    """A .pvd collection text: one DataSet per (file, timestep)."""
    rows = "".join(
        f'<DataSet timestep="{t:.9g}" group="" part="0" file="{f}"/>\n'
        for f, t in zip(files, timesteps, strict=True)
    )
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"<Collection>\n{rows}</Collection>\n</VTKFile>\n"
    )


def spheres_polydata(run, snapshot):
    body = run["sphere_body"].values
    centres = geometry.sphere_centres(run, snapshot)
    return polydata(
        centres,
        point_data={
            "radius": run["sphere_radius"].values,
            "body_id": body,
            "displacement": run["body_displacement"].values[snapshot][body],
            "layer": run["layer"].values[body],
        },
        verts=np.arange(len(body))[:, None],
    )


def contacts_polydata(run, snapshot):
    contacts = geometry.particle_contacts(geometry.contacts_at(run, snapshot))
    centroids = run["body_position"].values[snapshot]
    return polydata(
        centroids,
        point_data={
            "body_id": np.arange(len(centroids)),
            "displacement": run["body_displacement"].values[snapshot],
            "layer": run["layer"].values,
        },
        cell_data={
            "normal_force": contacts["contact_normal_force"].values,
            "force": contacts["contact_force"].values,
        },
        lines=np.column_stack([contacts["contact_body1"].values, contacts["contact_body2"].values]),
    )


def box_polydata(run, snapshot):
    walls = geometry.box_outline(run, snapshot)
    corners = np.concatenate(list(walls.values()))
    moving = [name.startswith("upper") or name == "top_plate" for name in walls]
    return polydata(
        corners,
        cell_data={"moving": np.array(moving, np.uint8)},
        polys=np.arange(len(corners)).reshape(-1, 4),
    )


def export_vtk(run_path_or_ds, out_dir):
    """Write every snapshot of a run (file path or Dataset) to ``out_dir``; returns the paths.

    The box is left out (with a warning) when its geometry cannot be found (see
    ``geometry.box_dimensions``).
    """
    if isinstance(run_path_or_ds, xr.Dataset):
        run = run_path_or_ds
    else:
        path = Path(run_path_or_ds)
        if not path.is_file():
            raise FileNotFoundError(f"RUN: file not found: {path}")
        with xr.open_dataset(path) as ds:
            run = ds.load()
    geometry.require(
        run, "snapshot_shear_strain", "body_displacement", "sphere_body", "sphere_offset"
    )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    writers = {"spheres": spheres_polydata, "contacts": contacts_polydata, "box": box_polydata}
    try:
        geometry.box_dimensions(run)
    except ValueError as error:
        warnings.warn(f"export_vtk: no box files: {error}", stacklevel=2)
        del writers["box"]
    strains = run["snapshot_shear_strain"].values
    written = []
    for kind, writer in writers.items():
        names = [f"{kind}_{k:04d}.vtp" for k in range(len(strains))]
        for k, name in enumerate(names):
            written.append(write_text_atomically(writer(run, k), out_dir / name))
        written.append(write_text_atomically(collection(names, strains), out_dir / f"{kind}.pvd"))
    return written
