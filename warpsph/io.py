"""H5MD 1.1 output and checkpoints, written so that a crash never leaves a half-written result.

A run writes ``DIR/NAME.h5.part`` while it goes and renames it to ``DIR/NAME.h5`` when it ends
(``/parameters`` attribute ``status``: "running", then "complete"). Checkpoints are separate
files, each written to a temporary name and renamed, so the last one is always whole.

Layout (H5MD 1.1): ``/h5md`` (version, creator), ``/particles/all/<field>/{value,step,time}``
with the model's output fields (``position`` [m], ``velocity`` [m/s], ``density`` [kg/m^d],
``pressure``, ``number_density`` [1/m^d], ``species`` (phase id), ``id`` (persistent particle
id), ``concentration`` with the diffusion term; a scene may store fewer, ``Setup.frame_fields``,
the position always), their units as UDUNITS strings on the ``value`` datasets and "s" on
``time``; ``mass`` [kg] (fixed); ``/particles/all/box`` with ``edges`` as a time series and
``offset``; ``/parameters`` with the run's parameters as JSON (SI units), the warpsph version,
device, seed and terms; ``/observables/bodies/{force,torque}`` with the force and torque on each
solid body at every frame (models with walls); ``/results`` for the scenario's results.
Particles are stored in id order in every frame. A complete run also gets ``NAME.xdmf``, an
XDMF index of the same datasets that ParaView opens as a time series.
"""

import json
import os

import time as wallclock

import h5py
import numpy as np


FLUSH_EVERY = 5.0  # [s] of wall-clock time between flushes of the running file
BUFFER_FRAMES = 64  # frames queued before they are written


def atomic_path(path: str) -> str:
    return path + ".tmp"


def reason(exc: Exception) -> str:
    """An h5py error's message, one line."""
    text = str(exc.args[0]) if exc.args else str(exc)
    return text.splitlines()[0] if text else type(exc).__name__


def udunits(unit: str, dim: int) -> str:
    """A field's unit (warpsph.terms.Field: d for the dimension) as a UDUNITS string for ``dim``."""
    return unit.replace("m1-d", f"m{1 - dim}").replace("m-d", f"m-{dim}")


class H5MDWriter:
    """Appends frames to ``path + '.part'``; ``close(complete=True)`` renames it to ``path``."""

    def __init__(self, path: str, *, parameters: dict, meta: dict, domain, dim: int, mass: np.ndarray, fields,
                 resume: bool = False):
        """``fields``: the model's fields with an output name (warpsph.terms.Field) that the frames
        store (warpsph.run.stored_fields), each in every frame as /particles/all/<output>."""
        self.path = path
        self.part = path + ".part"
        self.dim = dim
        self.fields = {f.output: f for f in fields}
        self.edges = (np.asarray(domain.hi) - np.asarray(domain.lo))[:dim]
        self._flushed = wallclock.monotonic()
        self._queue = []
        if resume and os.path.exists(self.part):
            try:
                self.f = h5py.File(self.part, "a")
            except OSError as exc:
                raise ValueError(f"{self.part}: the stopped run's file cannot be opened to continue it: "
                                 f"{reason(exc)}") from None
            return
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        self.f = f = h5py.File(self.part, "w")
        h = f.create_group("h5md")
        h.attrs["version"] = np.array([1, 1], dtype=np.int32)
        h.create_group("creator").attrs.update({"name": "warpsph", "version": meta["version"]})
        h.create_group("author").attrs["name"] = meta.get("author", "warpsph user")
        all_ = f.create_group("particles/all")
        box = all_.create_group("box")
        box.attrs["dimension"] = np.int32(dim)
        box.attrs["boundary"] = np.array([b"periodic" if p else b"none" for p in domain.periodic[:dim]])
        box.create_group("edges")  # a time series (one value per frame), as MDAnalysis reads it
        box.create_dataset("offset", data=np.asarray(domain.lo)[:dim]).attrs["unit"] = "m"
        all_.create_dataset("mass", data=mass).attrs["unit"] = "kg"
        for name in self.fields:
            all_.create_group(name)
        prm = f.create_group("parameters")
        prm.attrs["json"] = json.dumps(parameters, sort_keys=True)
        for key, value in meta.items():
            prm.attrs[key] = value
        prm.attrs["status"] = "running"
        f.create_group("results")
        f.flush()

    def truncate_after(self, step: int):
        """Drop frames after ``step`` (a restart rewrites them)."""
        for path in [*(f"particles/all/{n}" for n in [*self.fields, "box/edges"]),
                     *(f"observables/bodies/{n}" for n in ("force", "torque"))]:
            if path not in self.f:
                continue
            g = self.f[path]
            if "step" not in g:
                continue
            keep = int(np.searchsorted(g["step"][:], step, side="right"))
            for ds in ("value", "step", "time"):
                g[ds].resize(keep, axis=0)

    def write_frame(self, step: int, time: float, host: dict):
        """Queue one frame (``host``: state fields sorted by particle id); queued frames reach the
        file every BUFFER_FRAMES frames or FLUSH_EVERY seconds, and at every status change."""
        frame = {name: host[f.name][:, :self.dim] if host[f.name].ndim == 2 else host[f.name]
                 for name, f in self.fields.items()}
        self._queue.append((step, time, frame))
        if len(self._queue) >= BUFFER_FRAMES or wallclock.monotonic() - self._flushed > FLUSH_EVERY:
            self.flush()

    def flush(self):
        """Write the queued frames and flush the file."""
        if self._queue:
            steps = np.array([q[0] for q in self._queue], dtype=np.int64)
            times = np.array([q[1] for q in self._queue])
            series = {name: (np.stack([q[2][name] for q in self._queue]), udunits(f.unit, self.dim))
                      for name, f in self.fields.items()}
            series["box/edges"] = (np.repeat(self.edges[None], len(steps), axis=0), "m")
            for name, (values, unit) in series.items():
                g = self.f[f"particles/all/{name}"]
                if "value" not in g:  # H5MD 1.1: the units on the value and time datasets
                    g.create_dataset("value", data=values, maxshape=(None,) + values.shape[1:],
                                     chunks=(1,) + values.shape[1:]).attrs["unit"] = unit
                    g.create_dataset("step", data=steps, maxshape=(None,))
                    g.create_dataset("time", data=times, maxshape=(None,)).attrs["unit"] = "s"
                    continue
                k = g["step"].shape[0]
                for ds, data in (("value", values), ("step", steps), ("time", times)):
                    g[ds].resize(k + len(steps), axis=0)
                    g[ds][k:] = data
            self._queue = []
        self.f.flush()
        self._flushed = wallclock.monotonic()

    def write_bodies(self, step: int, time: float, names, values: dict):
        """The force [N] and torque [N m] on each body (Solver.body_forces) at one time, appended to
        the H5MD time series /observables/bodies/{force,torque}/{value,step,time} (value: (times,
        bodies, 3); the attribute ``bodies`` names them)."""
        for name, unit in (("force", "N"), ("torque", "N m")):
            path = f"observables/bodies/{name}"
            value = np.asarray(values[name], dtype=np.float64)[None]
            if path not in self.f:
                g = self.f.create_group(path)
                g.attrs["bodies"] = json.dumps(list(names))
                g.create_dataset("value", data=value, maxshape=(None,) + value.shape[1:]).attrs["unit"] = unit
                g.create_dataset("step", data=[step], maxshape=(None,))
                g.create_dataset("time", data=[time], maxshape=(None,)).attrs["unit"] = "s"
                continue
            g = self.f[path]
            k = g["step"].shape[0]
            for ds, data in (("value", value), ("step", [step]), ("time", [time])):
                g[ds].resize(k + 1, axis=0)
                g[ds][k:] = data

    def set_status(self, status: str, **attrs):
        self.flush()
        self.f["parameters"].attrs["status"] = status
        self.f["parameters"].attrs.update(attrs)
        self.f.flush()

    def write_results(self, results: dict, checks=()):
        """The scenario's results under /results, and its Checks of them as JSON in the
        ``checks`` attribute of /parameters."""
        self.flush()
        group = self.f["results"]
        for key, value in results.items():
            if key in group:
                del group[key]
            group.create_dataset(key, data=np.asarray(value))
        self.f["parameters"].attrs["checks"] = json.dumps([c.as_dict() for c in checks])

    def close(self, complete: bool):
        self.set_status("complete" if complete else self.f["parameters"].attrs["status"])
        self.f.close()
        if complete:
            os.replace(self.part, self.path)
            write_xdmf(self.path)


def write_xdmf(h5_path: str) -> str:
    """Write ``NAME.xdmf`` beside ``NAME.h5``: the run as an XDMF time series of point clouds with
    every per-particle field, for ParaView and VTK's ``vtkXdmfReader``. Returns its path."""
    with h5py.File(h5_path, "r") as f:
        g = f["particles/all"]
        times = g["position/time"][:]
        n, dim = g["position/value"].shape[1:]
        fields = {name: g[f"{name}/value"] for name in g if isinstance(g[name], h5py.Group) and "value" in g[name]}
        shapes = {name: ds.shape for name, ds in fields.items()}
        dtypes = {name: ("Int", 4) if ds.dtype.kind == "i" else ("Float", ds.dtype.itemsize) for name, ds in fields.items()}
    h5 = os.path.basename(h5_path)

    def slab(name, k):
        shape = shapes[name]
        comps = shape[2] if len(shape) == 3 else 1
        number, size = dtypes[name]
        dims = f"{n} {comps}" if comps > 1 else f"{n}"
        full = " ".join(map(str, shape))
        start = f"{k} 0 0" if comps > 1 else f"{k} 0"
        stride = "1 1 1" if comps > 1 else "1 1"
        count = f"1 {n} {comps}" if comps > 1 else f"1 {n}"
        rank = len(shape)
        return (f'<DataItem ItemType="HyperSlab" Dimensions="{dims}" Type="HyperSlab">'
                f'<DataItem Dimensions="3 {rank}" Format="XML">{start} {stride} {count}</DataItem>'
                f'<DataItem Dimensions="{full}" NumberType="{number}" Precision="{size}" Format="HDF">'
                f'{h5}:/particles/all/{name}/value</DataItem></DataItem>')

    grids = []
    for k, t in enumerate(times):
        attrs = "".join(f'<Attribute Name="{name}" AttributeType="{"Vector" if len(shapes[name]) == 3 else "Scalar"}" '
                        f'Center="Node">{slab(name, k)}</Attribute>' for name in fields if name != "position")
        grids.append(f'<Grid Name="frame{k}" GridType="Uniform"><Time Value="{float(t)!r}"/>'
                     f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>'
                     f'<Geometry GeometryType="{"XYZ" if dim == 3 else "XY"}">{slab("position", k)}</Geometry>'
                     f"{attrs}</Grid>\n")
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="2.0"><Domain>'
            '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">\n'
            + "".join(grids) + "</Grid></Domain></Xdmf>\n")
    path = os.path.splitext(h5_path)[0] + ".xdmf"
    with open(atomic_path(path), "w") as out:
        out.write(text)
    os.replace(atomic_path(path), path)
    return path


def write_checkpoint(path: str, host: dict, *, step: int, time: float, parameters: dict, meta: dict):
    """Write the state fields ``host`` (a model's primary fields) to ``path`` atomically (temporary
    file, then rename)."""
    tmp = atomic_path(path)
    with h5py.File(tmp, "w") as f:
        for name, values in host.items():
            f.create_dataset(name, data=values)
        f.attrs["step"] = step
        f.attrs["time"] = time
        f.attrs["json"] = json.dumps(parameters, sort_keys=True)
        for key, value in meta.items():
            f.attrs[key] = value
    os.replace(tmp, path)


def read_checkpoint(path: str):
    """(arrays, step, time, parameters) from a checkpoint file; a ValueError naming the file and
    what of it cannot be read."""
    what = "it as HDF5"
    try:
        with h5py.File(path, "r") as f:
            arrays = {}
            for name in f:
                what = f"its dataset {name!r}"
                if isinstance(f[name], h5py.Dataset):
                    arrays[name] = f[name][:]
            what = "its positions 'x'"
            if "x" not in arrays:
                raise KeyError("no such dataset")
            what = "its attributes step, time and json"
            return arrays, int(f.attrs["step"]), float(f.attrs["time"]), json.loads(f.attrs["json"])
    except (OSError, KeyError, ValueError) as exc:
        raise ValueError(f"restart file {path!r} is not a whole warpsph checkpoint: cannot read {what} "
                         f"({reason(exc)})") from None
