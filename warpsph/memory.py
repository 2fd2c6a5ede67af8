"""The memory a run needs, estimated before anything is allocated, against what its device has free.

On its device a run holds the particle state (the model's fields: the 32-byte records of x, n, v
and P, one array for each other field), the scratch and keys of the sort into cells, and the
neighbour search: Verlet lists with room for LIST_HEADROOM times the most neighbours a particle
has on the initial lattice (one int32 each, grown from a first list of 32), or with search =
"cells" the cells' first places alone. On the host it holds the set-up's arrays, the frames
queued for the H5MD file (up to io.BUFFER_FRAMES, and their copy when they are written), one
frame and one checkpoint gathered in id order, and the frames the analysis reads back at the end.
On the CPU both are the same memory. ``warpsph run`` refuses a run whose estimate exceeds the free
memory (``check``); the estimate against the measured peak: tests/test_memory.py.
"""

from dataclasses import dataclass
import ctypes
import math
import os

import numpy as np
import warp as wp

from warpsph.io import BUFFER_FRAMES
from warpsph.kernels.passes import NeighbourRecord
from warpsph.neighbours import CELLS_PER_RADIUS, LIST_HEADROOM
from warpsph.params import ParameterError
from warpsph.state import NUMPY

FIRST_LIST = 32  # rows of the first Verlet list (neighbours.VerletList's capacity), kept while it grows
SORT_KEYS = 2 * 8 + 2 * 4  # [B a particle] the sort's int64 keys and int32 places, twice the particles each
LOADED = 16 * 2**20  # [B] what a run adds beyond its arrays: modules loaded, HDF5's buffers (CPU, measured)


def field_bytes(field, dim: int = 3) -> int:
    """Bytes of one particle's value of ``field`` (warpsph.terms.Field); ``dim``: of a vector, only
    its first dim components (as a frame stores it)."""
    kind, comps = NUMPY[field.dtype]
    return np.dtype(kind).itemsize * (min(comps, dim) if comps == 3 else comps)


def lattice_neighbours(dim: int, radius: float) -> int:
    """Points of the unit lattice within ``radius`` of a point, the point left out: the longest
    Verlet list of a lattice of spacing dx, radius in units of dx."""
    reach = int(math.floor(radius))
    axis = np.arange(-reach, reach + 1)
    squares = sum(np.meshgrid(*[axis ** 2] * dim, indexing="ij"))
    return int(np.count_nonzero(squares <= radius ** 2)) - 1


@dataclass(frozen=True)
class Estimate:
    """What a run of ``count`` particles needs [B]: what it holds on its ``device`` and on the
    ``host`` by name, and the most each holds for a while over that: the first Verlet list while
    the lists grow (or the sort's keys) on the device, the output buffers on the host. On the CPU
    the two never coincide: the lists grow at the start, the buffers fill later."""

    count: int
    device: dict
    host: dict
    device_while: int
    host_while: int

    def need(self, cpu: bool) -> tuple:
        """(device, host) peaks [B]; on the ``cpu`` both are the device's."""
        device, host = sum(self.device.values()), sum(self.host.values())
        if cpu:
            return device + host + max(self.device_while, self.host_while), 0
        return device + self.device_while, host + self.host_while

    def describe(self) -> str:
        parts = {**self.device, **self.host, "output buffers": self.host_while}
        return ", ".join(f"{name} {gigabytes(b)}" for name, b in parts.items() if b >= 0.01 * sum(parts.values()))


def gigabytes(b: float) -> str:
    return f"{b / 1e9:.3g} GB"


def estimate(*, count: int, dim: int, radius: float, fields, frames: int, stored: int, setup_bytes: int,
             search: str = "lists") -> Estimate:
    """The memory of a run of ``count`` particles in ``dim`` dimensions: its model's ``fields``
    (warpsph.terms.Field), a search radius of ``radius`` lattice spacings (support (1 + skin) /
    dx), ``frames`` output frames of ``stored`` bytes a particle each, and set-up arrays of
    ``setup_bytes``; ``search``: "lists" or "cells"."""
    near = {name for name in NeighbourRecord.vars}
    state = ctypes.sizeof(NeighbourRecord.ctype) + sum(field_bytes(f) for f in fields if f.name not in near)
    scratch = sum({(NUMPY[f.dtype]): field_bytes(f) for f in fields}.values())  # one array per element type
    cells = 4 * (CELLS_PER_RADIUS / radius) ** dim  # the cells' first places, about
    device = {"state": state * count, "sort": scratch * count, "cells": int(cells * count)}
    growing = SORT_KEYS * count
    if search == "lists":
        rows = int(lattice_neighbours(dim, radius) * LIST_HEADROOM) + 1
        device["lists"] = (4 * rows + 4 + 16) * count  # entries, counts, sorted positions
        growing = max(growing, 4 * FIRST_LIST * count)
    primary = sum(field_bytes(f) for f in fields if f.primary)
    buffers = (min(frames, BUFFER_FRAMES) + 1 + frames) * stored + primary  # queued, written, read back; a checkpoint
    return Estimate(count, device, {"set-up": setup_bytes, "loaded": LOADED}, growing, buffers * count)


def free_memory(device) -> tuple:
    """(free on ``device``, free on the host) [B]: a CUDA device's free memory; the host's
    available memory (MemAvailable), which on the CPU device is both."""
    host = available_host_memory()
    d = wp.get_device(device)
    return (d.free_memory if d.is_cuda else host), host


def available_host_memory() -> int:
    """The host memory [B] that can be allocated without swapping (Linux's MemAvailable)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def check(need: Estimate, device, what: str):
    """A ParameterError where ``need`` does not fit the free memory of ``device`` (on the CPU its
    device and host parts together), naming ``what`` (the run and its parameters), the estimate
    and the free memory."""
    device_free, host_free = free_memory(device)
    device_need, host_need = need.need(cpu=not wp.get_device(device).is_cuda)
    if device_need <= device_free and host_need <= host_free:
        return
    where = (f"{gigabytes(device_need)} on {device or wp.get_device()}, which has {gigabytes(device_free)} free"
             if device_need > device_free else f"{gigabytes(host_need)} of host memory, which has "
             f"{gigabytes(host_free)} free")
    lists = (f"; --search cells leaves out the lists ({gigabytes(need.device['lists'])})" if "lists" in need.device
             else "")
    raise ParameterError(f"{what}: {need.count:.4g} particles need about {where} ({need.describe()}); allowed: "
                         f"fewer particles{lists}")
