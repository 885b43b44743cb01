"""Specimen and run files written and read with the netCDF4 library alone, in the layout that
xarray writes (CF ``coordinates`` attributes, NaN as the floats' fill value, zlib level 4 with
shuffle on numeric arrays, variable-length strings).

A simulation's process thus loads neither xarray nor pandas, about 40 MB of resident memory
per job (docs/benchmarks.md, "Where a run's memory goes"). The analysis opens the files with
xarray as if xarray had written them; tests/store/test_netcdf.py holds that.
"""

from dataclasses import dataclass, field

import numpy as np

COMPRESSION_LEVEL = 4


@dataclass
class Variable:
    """One netCDF variable: its dimensions, values and attributes (units, long_name...)."""

    dims: tuple
    data: np.ndarray
    attrs: dict = field(default_factory=dict)

    def __post_init__(self):
        self.dims = tuple(self.dims)
        self.data = np.asarray(self.data)
        if self.data.ndim != len(self.dims):
            raise ValueError(f"{self.data.ndim}-d values for dimensions {self.dims}")


@dataclass
class Fields:
    """A file's content: its variables in the order they are written, the names of those
    that are coordinates (labels of other variables, as in an xarray Dataset), and the
    global attributes."""

    variables: dict
    coordinates: tuple = ()
    attrs: dict = field(default_factory=dict)

    def __contains__(self, name):
        return name in self.variables

    def __getitem__(self, name):
        return self.variables[name]


def dimensions(fields):
    """Each dimension's length, in the order the variables first use them; a dimension used
    with two lengths is an error."""
    sizes = {}
    for name, var in fields.variables.items():
        for dim, size in zip(var.dims, var.data.shape, strict=True):
            if sizes.setdefault(dim, size) != size:
                raise ValueError(f"{name}: dimension {dim} has length {size}, not {sizes[dim]}")
    return sizes


def coordinate_attributes(fields):
    """The CF ``coordinates`` attribute of each variable, and the global one: a coordinate
    that is not its own dimension labels every other non-coordinate variable whose dimensions
    include its own; the coordinates that label none are listed globally (xarray's rule, so
    that it reads them back as coordinates)."""
    variables = fields.variables
    labels = [c for c in fields.coordinates if (c,) != variables[c].dims]
    per_variable = {}
    for name, var in variables.items():
        if name in labels:
            continue
        mine = sorted(c for c in labels if set(variables[c].dims) <= set(var.dims))
        if mine:
            per_variable[name] = " ".join(mine)
    used = {c for text in per_variable.values() for c in text.split()}
    return per_variable, " ".join(sorted(set(labels) - used))


def _create(nc, name, var, complevel):
    kind = var.data.dtype.kind
    if kind in "UO":
        v = nc.createVariable(name, str, var.dims)
        v[:] = np.asarray(var.data, dtype=object)
        return v
    if kind not in "iuf":
        raise TypeError(f"{name}: cannot write values of dtype {var.data.dtype}")
    compressed = {"zlib": True, "complevel": complevel, "shuffle": True} if var.dims else {}
    fill = np.nan if kind == "f" else None
    v = nc.createVariable(name, var.data.dtype, var.dims, fill_value=fill, **compressed)
    v[...] = var.data
    return v


def write(fields, path, complevel=COMPRESSION_LEVEL):
    """``fields`` to a netCDF-4 file at ``path``."""
    import netCDF4

    per_variable, global_coordinates = coordinate_attributes(fields)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        for dim, size in dimensions(fields).items():
            nc.createDimension(dim, size)
        for name, var in fields.variables.items():
            v = _create(nc, name, var, complevel)
            attrs = dict(var.attrs)
            if name in per_variable:
                attrs["coordinates"] = per_variable[name]
            v.setncatts(attrs)
        attrs = dict(fields.attrs)
        if global_coordinates:
            attrs["coordinates"] = global_coordinates
        nc.setncatts(attrs)


def read(path):
    """A file's Fields; floats keep their NaN fill values as NaN, strings come as str."""
    import netCDF4

    with netCDF4.Dataset(path, "r") as nc:
        nc.set_auto_mask(False)
        listed = nc.getncattr("coordinates") if "coordinates" in nc.ncattrs() else ""
        coordinates = set(str(listed).split())
        variables = {}
        for name, v in nc.variables.items():
            attrs = {k: v.getncattr(k) for k in v.ncattrs() if k != "_FillValue"}
            coordinates.update(attrs.pop("coordinates", "").split())
            if name in v.dimensions:
                coordinates.add(name)
            data = v[...]
            if v.dtype is str:
                data = np.asarray(data, dtype=str)
            variables[name] = Variable(v.dimensions, data, attrs)
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs() if k != "coordinates"}
    order = [name for name in variables if name in coordinates]
    return Fields(variables, tuple(order), attrs)
