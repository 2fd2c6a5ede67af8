"""Neighbour search on ``wp.HashGrid`` with periodic axes.

The grid is built on positions in *cell units*, ``q_a = (x_a - lo_a) / w_a``, with one cell
width ``w_a >= r_c`` per axis chosen so that every periodic length is a whole number of cells,
``L_a = dims_a * w_a``. HashGrid wraps cell indices modulo its dimensions, so a query near one
periodic face visits the cells at the opposite face; the pair distance is then taken as the
minimum image (``kernels.geometry.minimum_image``). Non-periodic axes get ``w_a = r_c`` and
enough cells that the wrap never aliases a real neighbour. Queries use the radius
``r_c / min_a w_a`` (at most 1 cell), so they visit at most 3 cells per axis.
"""

import math

import numpy as np
import warp as wp

from warpsph.kernels.geometry import Box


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

    def __init__(self, *, lo, hi, periodic, support: float, count: int, dim: int, device):
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        length = hi - lo
        width = np.empty(3)
        dims = np.empty(3, dtype=int)
        for a in range(3):
            if a >= dim:
                width[a], dims[a] = support, 1
            elif periodic[a]:
                dims[a] = int(math.floor(length[a] / support * (1 + 1e-12)))
                if dims[a] < 2:
                    raise ValueError(
                        f"the periodic length along axis {'xyz'[a]} is {length[a]:.6g} m; it must be "
                        f"at least 2 support radii ({2 * support:.6g} m) for minimum-image pairs")
                width[a] = length[a] / dims[a]
            else:
                width[a] = support
                dims[a] = int(math.ceil(length[a] / support)) + 3
        self.support = float(support)
        self.query_radius = float(support / width[:dim].min())
        self.inv_width = wp.vec3(*(1.0 / width))
        self.lo = wp.vec3(*lo)
        self.dims = tuple(int(d) for d in dims)
        self.device = device
        self.grid = wp.HashGrid(*self.dims, device=device)
        self.points = wp.empty(count, dtype=wp.vec3, device=device)
        self._cells = None

    def build(self, x: wp.array):
        """Rebuild the grid from positions x [m]."""
        if self._cells is None or self._cells[0] is not x:  # launch recorded once per position array
            self._cells = (x, wp.launch(cell_coordinates, dim=x.shape[0], inputs=[x, self.lo, self.inv_width, self.points],
                                        device=self.device, record_cmd=True))
        self._cells[1].launch()
        self.grid.build(self.points, 1.0)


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
