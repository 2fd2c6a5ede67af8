"""Particle state: one ``wp.array`` per field of the model (warpsph.model), one entry per particle
(fluid and solid), on one device. x, n, v and P are strided views into one array of 32-byte
records (``near``, kernels.passes.NeighbourRecord), which the passes read of a neighbour at one address.

Positions are float32 vec3 in every dimension (2D runs keep z = 0). ``pid`` is a persistent
particle id kept through any reordering; random numbers are keyed by it. ``phase`` indexes the
model's phases. The fields a model's terms do not need are not allocated.
"""

import ctypes

import numpy as np
import warp as wp

from warpsph.kernels.passes import NeighbourRecord

NUMPY = {wp.vec3: (np.float32, 3), wp.vec2: (np.float32, 2), float: (np.float32, 1), wp.float32: (np.float32, 1), wp.int32: (np.int32, 1)}


def host_shape(field, count: int) -> tuple:
    comps = NUMPY[field.dtype][1]
    return (count, comps) if comps > 1 else (count,)


def allocate(fields, count: int, device) -> tuple:
    """(arrays, near): a zero array of ``count`` per field, those of ``NeighbourRecord``'s fields (core fields
    of every model, warpsph.model) strided views into ``near``, one record per particle."""
    near = wp.zeros(count, dtype=NeighbourRecord, device=device)
    arrays = {}
    for f in fields:
        if f.name in NeighbourRecord.vars and count > 0:  # (an empty array has no address: a rank with no particles)
            arrays[f.name] = view = wp.array(ptr=near.ptr + getattr(NeighbourRecord.ctype, f.name).offset, dtype=f.dtype,
                                             shape=(count,), strides=(ctypes.sizeof(NeighbourRecord.ctype),), device=device)
            view._ref = near  # the view keeps the records alive, as Warp's own views do
        else:
            arrays[f.name] = wp.zeros(count, dtype=f.dtype, device=device)
    return arrays, near


class State:
    """The particle arrays of a model's ``fields``, as attributes (``state.x``), and ``near``, the
    records that x, n, v and P are views into."""

    def __init__(self, fields, arrays: dict, near):
        self.fields = tuple(fields)
        self.arrays = arrays
        self.near = near
        self.count = arrays["x"].shape[0]
        self.device = arrays["x"].device

    def __getattr__(self, name):
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(f"the state has no field {name!r} (its model's terms do not need it)") from None

    @classmethod
    def from_numpy(cls, fields, host: dict, device) -> "State":
        """A state from host arrays; fields missing from ``host`` are zero, pid is 0..N-1. Host
        arrays of fields the model does not have are an error (a scenario that sets a field its
        terms do not use has forgotten a term)."""
        names = {f.name for f in fields}
        unknown = sorted(set(host) - names)
        if unknown:
            raise ValueError(f"initial state: fields {unknown} are not fields of the model ({', '.join(sorted(names))})")
        count = len(host["x"])
        state = cls.zeros(fields, count, device)
        for f in fields:
            if f.name in host:
                values = np.asarray(host[f.name], dtype=NUMPY[f.dtype][0])
                state.arrays[f.name].assign(values.reshape(host_shape(f, count)))
            elif f.name == "pid":
                state.pid.assign(np.arange(count, dtype=np.int32))
        return state

    @classmethod
    def zeros(cls, fields, count: int, device) -> "State":
        """A state of ``count`` particles, every field zero, made on ``device`` (no host copy)."""
        return cls(fields, *allocate(fields, count, device))

    def to_numpy(self, names=None) -> dict:
        """Host arrays of the named fields (all by default), contiguous: x, n, v and P copied out of
        their records; on the CPU the others are the state's own memory, as ``wp.array.numpy``."""
        return {name: np.ascontiguousarray(self.arrays[name].numpy()) for name in (names or self.arrays)}

    @property
    def storage(self) -> dict:
        """The arrays that hold the state's memory (what warpsph.bench counts): ``near`` and each
        field that is not a view into it."""
        return {"near": self.near, **{name: a for name, a in self.arrays.items() if name not in NeighbourRecord.vars}}

    def primary(self) -> list:
        """Names of the fields that define a run (checkpointed)."""
        return [f.name for f in self.fields if f.primary]

    def struct(self, types):
        """The kernels' ``Particles`` struct over these arrays."""
        s = types.Particles()
        for name, a in self.arrays.items():
            setattr(s, name, a)
        s.near = self.near
        return s
