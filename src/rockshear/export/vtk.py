"""A run's snapshots as a ParaView series: VTK XML PolyData (.vtp) plus .pvd collections.

Written without the vtk package: an XML header and the arrays as raw little-endian binary in
one ``AppendedData`` block (each array preceded by its byte count as UInt64), which ParaView
reads directly and is several times smaller and faster than ascii (``encoding="ascii"``
writes the readable form). ``read_polydata`` reads either back. Per snapshot k:

- ``spheres_k.vtp``: one point (with a vertex cell) per member sphere at its world centre;
  point data ``radius`` (m), ``body_id``, ``displacement`` (m, the clump's since shearing
  began), ``layer``, ``orientation`` (the clump's unit quaternion w, x, y, z, principal
  frame to world), ``major_axis`` (the clump's first principal axis in the world frame, to
  orient glyphs) and ``velocity`` (m/s) when the run's snapshots hold velocities. In
  ParaView: Glyph, Sphere, scale by ``radius``, scale factor 2 (the glyph sphere has radius
  0.5); examples/paraview_snapshot.py does it.
- ``contacts_k.vtp``: one line per particle-particle contact between the two clump centroids
  (two points of its own per line, so that the line's point data are its own); point data
  ``normal_force`` (N), ``body_id``, ``displacement``, ``layer`` (of the body at that end);
  cell data ``normal_force`` (N) and ``force`` (N, on body 1). Tube filter, radius varied by
  the point data ``normal_force``, draws the force chains.
- ``box_k.vtp``: the box walls as quads (lower box fixed, upper box and top plate shifted
  by the shear displacement); cell data ``moving`` (1: moves with the upper box).

``spheres.pvd``, ``contacts.pvd`` and ``box.pvd`` list the snapshots with timestep = the
shear strain reached. Each file is written to a temporary name and moved into place.
"""

import re
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from ..analysis import geometry
from ..store.files import write_atomically_with, write_text_atomically

VTK_DTYPES = {
    "Float64": "<f8",
    "Float32": "<f4",
    "Int64": "<i8",
    "Int32": "<i4",
    "UInt8": "u1",
    "UInt64": "<u8",
    "UInt32": "<u4",
    "Int8": "i1",
}


def _vtk_type(dtype):
    if dtype.kind == "f":
        return "Float64"
    return f"{'UInt' if dtype.kind in 'ub' else 'Int'}{8 * dtype.itemsize}"


class _Arrays:
    """DataArray elements, ascii inline or binary appended (their bytes kept in order)."""

    def __init__(self, encoding):
        if encoding not in ("appended", "ascii"):
            raise ValueError(f"VTK encoding: {encoding!r}; allowed: 'appended', 'ascii'")
        self.encoding, self.blocks, self.offset = encoding, [], 0

    def element(self, name, values):
        values = np.asarray(values)
        components = 1 if values.ndim == 1 else values.shape[1]
        kind = _vtk_type(values.dtype)
        head = f'<DataArray type="{kind}" Name="{name}" NumberOfComponents="{components}" '
        if self.encoding == "ascii":
            fmt = "%.9g" if kind == "Float64" else "%d"
            text = " ".join(fmt % v for v in values.ravel())
            return head + f'format="ascii">\n{text}\n</DataArray>\n'
        raw = np.ascontiguousarray(values, dtype=VTK_DTYPES[kind]).tobytes()
        block = np.uint64(len(raw)).astype("<u8").tobytes() + raw
        element = head + f'format="appended" offset="{self.offset}"/>\n'
        self.blocks.append(block)
        self.offset += len(block)
        return element

    def tail(self):
        if self.encoding == "ascii":
            return b""
        return b'<AppendedData encoding="raw">\n_' + b"".join(self.blocks) + b"\n</AppendedData>\n"


def _cells(arrays, tag, connectivity, offsets):
    if len(offsets) == 0:
        return ""
    return (
        f"<{tag}>\n"
        + arrays.element("connectivity", np.asarray(connectivity, np.int64))
        + arrays.element("offsets", np.asarray(offsets, np.int64))
        + f"</{tag}>\n"
    )


def polydata(
    points,
    point_data=None,
    cell_data=None,
    verts=None,
    lines=None,
    polys=None,
    encoding="appended",
):
    """VTK XML PolyData as bytes. ``verts``/``lines``/``polys``: (n_cells, n_per_cell) point
    indices; cell data runs over verts, then lines, then polys (the VTK cell order)."""
    arrays = _Arrays(encoding)
    cells = {}
    for tag, cell in (("Verts", verts), ("Lines", lines), ("Polys", polys)):
        cell = np.zeros((0, 1), np.int64) if cell is None else np.asarray(cell, np.int64)
        cells[tag] = (cell.ravel(), cell.shape[1] * np.arange(1, len(cell) + 1))
    n = {tag: len(offsets) for tag, (_, offsets) in cells.items()}
    header = "" if encoding == "ascii" else ' header_type="UInt64"'
    parts = [
        '<?xml version="1.0"?>\n'
        f'<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian"{header}>\n'
        "<PolyData>\n"
        f'<Piece NumberOfPoints="{len(points)}" NumberOfVerts="{n["Verts"]}" '
        f'NumberOfLines="{n["Lines"]}" NumberOfStrips="0" NumberOfPolys="{n["Polys"]}">\n',
        "<PointData>\n",
        *(arrays.element(k, v) for k, v in (point_data or {}).items()),
        "</PointData>\n<CellData>\n",
        *(arrays.element(k, v) for k, v in (cell_data or {}).items()),
        "</CellData>\n<Points>\n",
        arrays.element("Points", np.asarray(points, np.float64).reshape(-1, 3)),
        "</Points>\n",
        *(_cells(arrays, tag, *cells[tag]) for tag in ("Verts", "Lines", "Polys")),
        "</Piece>\n</PolyData>\n",
    ]
    return "".join(parts).encode() + arrays.tail() + b"</VTKFile>\n"


def read_polydata(path):
    """A .vtp file this module wrote (ascii or appended) as numpy arrays:
    {"counts": {piece attribute: int}, "points": (n, 3), "point_data": {name: array},
    "cell_data": {name: array}, "Verts"/"Lines"/"Polys": {"connectivity", "offsets"}}.
    Arrays of several components have shape (n, components)."""
    data = Path(path).read_bytes()
    head, _, appended = data.partition(b'<AppendedData encoding="raw">')
    if appended:
        appended = appended[appended.index(b"_") + 1 :]
    text = head.decode()
    piece = re.search(r"<Piece ([^>]*)>", text).group(1)

    def arrays(section):
        found = {}
        block = re.search(rf"<{section}>(.*?)</{section}>", text, re.DOTALL)
        pattern = r"<DataArray ([^>]*?)(/>|>([^<]*)</DataArray>)"
        for match in re.finditer(pattern, block.group(1) if block else ""):
            attrs = dict(re.findall(r'(\w+)="([^"]*)"', match.group(1)))
            dtype = np.dtype(VTK_DTYPES[attrs["type"]])
            if attrs["format"] == "ascii":
                values = np.array(match.group(3).split(), dtype=dtype)
            else:
                start = int(attrs["offset"])
                size = int(np.frombuffer(appended, "<u8", 1, start)[0])
                values = np.frombuffer(appended, dtype, size // dtype.itemsize, start + 8)
            components = int(attrs["NumberOfComponents"])
            found[attrs["Name"]] = values.reshape(-1, components) if components > 1 else values
        return found

    return {
        "counts": {k: int(v) for k, v in re.findall(r'(\w+)="(\d+)"', piece)},
        "points": arrays("Points")["Points"],
        "point_data": arrays("PointData"),
        "cell_data": arrays("CellData"),
        **{tag: arrays(tag) for tag in ("Verts", "Lines", "Polys")},
    }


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


def spheres_polydata(run, snapshot, encoding="appended"):
    body = run["sphere_body"].values
    centres = geometry.sphere_centres(run, snapshot)
    quaternion = run["body_quaternion"].values[snapshot]
    point_data = {
        "radius": run["sphere_radius"].values,
        "body_id": body,
        "displacement": run["body_displacement"].values[snapshot][body],
        "layer": run["layer"].values[body],
        "orientation": quaternion[body],
        "major_axis": geometry.rotate(quaternion, [1.0, 0.0, 0.0])[body],
    }
    if "body_velocity" in run:  # not every run file snapshots velocities
        point_data["velocity"] = run["body_velocity"].values[snapshot][body]
    return polydata(
        centres, point_data=point_data, verts=np.arange(len(body))[:, None], encoding=encoding
    )


def contacts_polydata(run, snapshot, encoding="appended"):
    contacts = geometry.particle_contacts(geometry.contacts_at(run, snapshot))
    centroids = run["body_position"].values[snapshot]
    ends = np.column_stack(
        [contacts["contact_body1"].values, contacts["contact_body2"].values]
    ).ravel()  # body at each end of each line, two points per line
    force = contacts["contact_normal_force"].values
    return polydata(
        centroids[ends],
        point_data={
            "normal_force": np.repeat(force, 2),
            "body_id": ends,
            "displacement": run["body_displacement"].values[snapshot][ends],
            "layer": run["layer"].values[ends],
        },
        cell_data={"normal_force": force, "force": contacts["contact_force"].values},
        lines=np.arange(len(ends)).reshape(-1, 2),
        encoding=encoding,
    )


def box_polydata(run, snapshot, encoding="appended"):
    walls = geometry.box_outline(run, snapshot)
    corners = np.concatenate(list(walls.values()))
    moving = [name.startswith("upper") or name == "top_plate" for name in walls]
    return polydata(
        corners,
        cell_data={"moving": np.array(moving, np.uint8)},
        polys=np.arange(len(corners)).reshape(-1, 4),
        encoding=encoding,
    )


def export_vtk(run_path_or_ds, out_dir, encoding="appended"):
    """Write every snapshot of a run (file path or Dataset) to ``out_dir``; returns the paths.
    ``encoding``: "appended" (raw binary, the default) or "ascii".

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
            content = writer(run, k, encoding)
            written.append(
                write_atomically_with(lambda tmp, c=content: tmp.write_bytes(c), out_dir / name)
            )
        written.append(write_text_atomically(collection(names, strains), out_dir / f"{kind}.pvd"))
    return written
