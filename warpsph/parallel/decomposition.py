"""Cutting the box into slabs, one per rank, and packing particle fields into MPI messages.

The global box is cut along one axis (``Slabs.axis``) into equal slabs; each rank owns the
particles whose position lies in its slab, and keeps halo copies of its neighbours' particles
within the Verlet-list radius r_list = r_c (1 + skin) of its slab edges. Across a periodic seam the
copies carry positions shifted by the period, so a rank's own box is not periodic along the split
axis.
"""

from dataclasses import dataclass
import math

import numpy as np

from warpsph.domain import Domain
from warpsph.params import ParameterError
from warpsph.state import NUMPY

SKIN = 0.1  # Verlet skin / support radius (the Solver's default)
HALO_MARGIN = 1e-6  # relative: the halo band is chosen in float64, the list is built in float32


@dataclass(frozen=True)
class Slabs:
    """Equal slabs of [lo, lo + length) [m] along ``axis``, one per rank, and the halo width [m]."""

    axis: int
    ranks: int
    lo: float
    length: float
    periodic: bool
    halo: float  # Verlet-list radius r_c (1 + skin) [m]

    @property
    def width(self) -> float:
        return self.length / self.ranks

    def bounds(self, rank: int) -> tuple:
        """[lo, hi) of the slab of ``rank`` [m]."""
        return self.lo + rank * self.width, self.lo + (rank + 1) * self.width

    def owner(self, xa: np.ndarray) -> np.ndarray:
        """Rank whose slab holds each coordinate xa [m] along the axis."""
        k = np.floor((xa.astype(np.float64) - self.lo) / self.width)
        return np.clip(k, 0, self.ranks - 1).astype(np.int64)

    def neighbours(self, rank: int) -> tuple:
        """(left, right) ranks; None beyond a non-periodic end."""
        left, right = rank - 1, rank + 1
        if self.periodic:
            return left % self.ranks, right % self.ranks
        return (left if left >= 0 else None), (right if right < self.ranks else None)

    def wrap(self, xa: np.ndarray) -> np.ndarray:
        """Coordinates along the axis mapped into [lo, lo + length) on a periodic axis, in float32
        as ``kernels.geometry.wrap_periodic`` does it."""
        if not self.periodic:
            return xa
        lo, period = np.float32(self.lo), np.float32(self.length)
        inv = np.float32(1.0 / float(period))
        return xa - np.floor((xa - lo) * inv) * period

    def local_domain(self, domain: Domain, rank: int) -> Domain:
        """The box of ``rank``: its slab and halo along the axis (the global end on a non-periodic
        axis), not periodic there."""
        a = self.axis
        lo, hi, periodic = list(domain.lo), list(domain.hi), list(domain.periodic)
        slab_lo, slab_hi = self.bounds(rank)
        left, right = self.neighbours(rank)
        lo[a] = slab_lo - self.halo if left is not None else domain.lo[a]
        hi[a] = slab_hi + self.halo if right is not None else domain.hi[a]
        periodic[a] = False
        return Domain(lo=tuple(lo), hi=tuple(hi), periodic=tuple(periodic))


def plan_slabs(domain: Domain, dim: int, support: float, ranks: int, axis=None, skin: float = SKIN) -> Slabs:
    """Slabs of ``domain`` for ``ranks`` ranks along ``axis`` (0, 1, 2 or None: the longest axis).
    Each slab must be at least one halo (r_c (1 + skin)) wide, so that halos and migrations only
    reach the nearest neighbours; otherwise a ``ParameterError`` says how many ranks fit."""
    length = np.asarray(domain.hi, dtype=np.float64) - np.asarray(domain.lo, dtype=np.float64)
    if axis is None:
        axis = int(np.argmax(length[:dim]))
    if not (isinstance(axis, int) and 0 <= axis < dim):
        name = "xyz"[axis] if axis in (0, 1, 2) else repr(axis)
        raise ParameterError(f"--split-axis {name}: allowed: one of {', '.join('xyz'[:dim])} (a {dim}D run)")
    if not (isinstance(ranks, int) and ranks >= 1):
        raise ParameterError(f"--ranks {ranks!r}: allowed: an integer >= 1")
    halo = support * (1 + skin)
    fit = int(math.floor(length[axis] / halo * (1 + 1e-12)))
    name = "xyz"[axis]
    if ranks > 1 and ranks > fit:
        kind = "periodic" if domain.periodic[axis] else "non-periodic"
        raise ParameterError(
            f"--ranks {ranks}: slabs along {name} ({kind}, {length[axis]:.6g} m long) would be "
            f"{length[axis] / ranks:.6g} m wide, less than the halo r_c (1 + skin) = {halo:.6g} m; "
            f"allowed: --ranks <= {max(fit, 1)} along {name}"
            + (f" (or --split-axis {'xyz'[int(np.argmax(length[:dim]))]}, the longest)" if fit < ranks else ""))
    return Slabs(axis=axis, ranks=ranks, lo=float(domain.lo[axis]), length=float(length[axis]),
                 periodic=bool(domain.periodic[axis]), halo=halo * (1 + HALO_MARGIN))


# --- packing fields into one float32 message -------------------------------------------------------

def pack(host: dict, fields, rows=slice(None)) -> np.ndarray:
    """The ``fields`` (warpsph.terms.Field) of ``host`` at ``rows`` as one (k, width) float32 array
    (int32 fields bit for bit)."""
    cols = []
    for f in fields:
        a = np.asarray(host[f.name][rows])
        a = a.reshape(len(a), NUMPY[f.dtype][1])
        cols.append(a.view(np.float32) if a.dtype == np.int32 else a.astype(np.float32, copy=False))
    return np.ascontiguousarray(np.concatenate(cols, axis=1))


def unpack(buf: np.ndarray, fields) -> dict:
    """Inverse of ``pack``."""
    out, c = {}, 0
    for f in fields:
        ntype, comps = NUMPY[f.dtype]
        col = np.ascontiguousarray(buf[:, c:c + comps])
        c += comps
        col = col.view(ntype) if ntype == np.int32 else col
        out[f.name] = col if comps > 1 else col[:, 0].copy()
    return out


def width_of(fields) -> int:
    return sum(NUMPY[f.dtype][1] for f in fields)


def position_columns(fields) -> tuple:
    """First columns of x and x_built in a message of ``fields``: shifted across the seam."""
    names = [f.name for f in fields]
    return tuple(width_of(fields[:names.index(name)]) for name in ("x", "x_built") if name in names)


def concat(parts, names) -> dict:
    return {name: np.concatenate([p[name] for p in parts]) for name in names}
