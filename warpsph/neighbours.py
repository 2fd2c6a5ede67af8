"""Neighbour search on ``wp.HashGrid`` with periodic axes.

The grid is built on positions in *cell units*, ``q_a = (x_a - lo_a) / w_a``, with one cell
width ``w_a >= r_c`` per axis chosen so that every periodic length is a whole number of cells,
``L_a = dims_a * w_a``. HashGrid wraps cell indices modulo its dimensions, so a query near one
periodic face visits the cells at the opposite face; the pair distance is then taken as the
minimum image (``kernels.geometry.minimum_image``). Non-periodic axes get ``w_a = r_c`` and
enough cells that the wrap never aliases a real neighbour. Queries use the radius
``r_c / min_a w_a`` cells; with ``cells_per_support = 1`` they visit at most 3 cells per axis,
with 2 (cells of half the support: fewer candidates, more cells) at most 5.
"""

import math
from typing import Any

import numpy as np
import warp as wp

from warpsph.kernels.geometry import Box


@wp.kernel
def cell_order(grid: wp.uint64, order: wp.array(dtype=wp.int32)):
    """order[k] = the particle at place k of the grid's cell-sorted list."""
    k = wp.tid()
    order[k] = wp.hash_grid_point_id(grid, k)


@wp.kernel
def gather(src: wp.array(dtype=Any), order: wp.array(dtype=wp.int32), dst: wp.array(dtype=Any)):
    k = wp.tid()
    dst[k] = src[order[k]]


@wp.kernel
def cell_coordinates(x: wp.array(dtype=wp.vec3), lo: wp.vec3, inv_width: wp.vec3,
                     q: wp.array(dtype=wp.vec3)):
    """q_i = (x_i - lo) / w, per axis."""
    i = wp.tid()
    q[i] = wp.cw_mul(x[i] - lo, inv_width)


class NeighbourGrid:
    """Hash grid over particle positions with periodic axes.

    Args:
        lo, hi: box corners [m]; periodic: one bool per axis; support: kernel support r_c [m].
    """

    def __init__(self, *, lo, hi, periodic, support: float, count: int, dim: int, device, cells_per_support: int = 1):
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        length = hi - lo
        cell = support / cells_per_support  # smallest cell width
        width = np.empty(3)
        dims = np.empty(3, dtype=int)
        for a in range(3):
            if a >= dim:
                width[a], dims[a] = cell, 1
            elif periodic[a]:
                if length[a] < 2 * support * (1 - 1e-12):
                    raise ValueError(
                        f"the periodic length along axis {'xyz'[a]} is {length[a]:.6g} m; it must be "
                        f"at least 2 support radii ({2 * support:.6g} m) for minimum-image pairs")
                dims[a] = int(math.floor(length[a] / cell * (1 + 1e-12)))
                width[a] = length[a] / dims[a]
            else:
                width[a] = cell
                dims[a] = int(math.ceil(length[a] / cell)) + 2 * cells_per_support + 1
        self.support = float(support)
        self.query_radius = float(support / width[:dim].min())
        self.inv_width = wp.vec3(*(1.0 / width))
        self.lo = wp.vec3(*lo)
        self.dims = tuple(int(d) for d in dims)
        self.device = device
        self.grid = wp.HashGrid(*self.dims, device=device)
        self.points = wp.empty(count, dtype=wp.vec3, device=device)
        self.grid.reserve(count)
        self._order = wp.empty(count, dtype=wp.int32, device=device)
        self._scratch = {t: wp.empty(count, dtype=t, device=device) for t in (wp.vec3, wp.float32, wp.int32)}

    def build(self, x: wp.array):
        """Rebuild the grid from positions x [m]."""
        wp.launch(cell_coordinates, dim=x.shape[0], inputs=[x, self.lo, self.inv_width, self.points],
                  device=self.device)
        self.build_from_cells()

    def build_from_cells(self):
        """Rebuild the grid from ``points``, the positions in cell units (the drift writes them)."""
        self.grid.build(self.points, 1.0)

    def sort_by_cell(self, arrays):
        """Reorder every array in ``arrays`` (in place) into the grid's cell order, so that
        neighbours lie close in memory; the grid must be built on the current positions."""
        n = self.points.shape[0]
        wp.launch(cell_order, dim=n, inputs=[self.grid.id, self._order], device=self.device)
        for a in arrays:
            scratch = self._scratch[a.dtype]
            wp.launch(gather, dim=n, inputs=[a, self._order, scratch], device=self.device)
            wp.copy(a, scratch)


def make_box(lo, hi, periodic) -> Box:
    """A ``Box`` struct for the kernels."""
    box = Box()
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    period = np.where(periodic, hi - lo, 0.0)
    box.lo = wp.vec3(*lo)
    box.hi = wp.vec3(*hi)
    box.period = wp.vec3(*period)
    box.inv_period = wp.vec3(*np.where(period > 0, 1.0 / np.where(period > 0, period, 1.0), 0.0))
    return box
