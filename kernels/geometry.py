"""The simulation box: periodic minimum images and wrapping, as Warp functions."""

import warp as wp


@wp.struct
class PeriodicBox:
    """Axis-aligned box [lo, hi) [m]; ``period`` is hi - lo on periodic axes and 0 elsewhere."""

    lo: wp.vec3
    hi: wp.vec3
    period: wp.vec3
    inv_period: wp.vec3  # 1 / period on periodic axes, 0 elsewhere


@wp.func
def minimum_image(d: wp.vec3, box: PeriodicBox) -> wp.vec3:
    """Shortest periodic image of the separation d = x_i - x_j [m]. Rounded half to even (one
    instruction; half away from zero takes four): the two differ only for |d_a| = L_a / 2, where
    both images lie beyond every search radius (L_a >= 2 radii), so no pair changes."""
    n = wp.vec3(wp.rint(d[0] * box.inv_period[0]), wp.rint(d[1] * box.inv_period[1]),
                wp.rint(d[2] * box.inv_period[2]))
    return d - wp.cw_mul(n, box.period)


@wp.func
def farther_than(x: wp.vec3, x_ref: wp.vec3, length: float, box: PeriodicBox) -> bool:
    """|x - x_ref| (minimum image) > length [m]: a particle past the Verlet list's trigger."""
    return wp.length_sq(minimum_image(x - x_ref, box)) > length * length


@wp.func
def wrap_periodic(x: wp.vec3, box: PeriodicBox) -> wp.vec3:
    """Map x back into [lo, hi) along the periodic axes."""
    s = x - box.lo
    n = wp.vec3(wp.floor(s[0] * box.inv_period[0]), wp.floor(s[1] * box.inv_period[1]),
                wp.floor(s[2] * box.inv_period[2]))
    return x - wp.cw_mul(n, box.period)


@wp.func
def outside_box(x: wp.vec3, box: PeriodicBox) -> bool:
    """True when x lies outside [lo, hi] along a non-periodic axis (or is not finite)."""
    for a in range(3):
        if box.period[a] == 0.0:
            if not (x[a] >= box.lo[a] and x[a] <= box.hi[a]):
                return True
        elif not wp.isfinite(x[a]):
            return True
    return False


@wp.struct
class Cells:
    """The cells of the neighbour search: cell (cx, cy, cz) = floor((x - lo) / w) per axis, wrapped
    modulo ``dims`` (HashGrid's convention); ``reach`` and ``span``: a search from cell c looks
    within the cells c - reach ... c - reach + span - 1 along each axis (2 and 5 where a cell is
    half the search radius; 0 and 1 on an axis 2D leaves out); along an axis of fewer cells than
    2 reach + 1, at each of its ``span`` = dims cells once (kernels.passes.search_start)."""

    lo: wp.vec3
    width: wp.vec3  # w per axis [m]
    inv_width: wp.vec3  # 1 / w per axis [1/m]
    dims: wp.vec3i
    reach: wp.vec3i
    span: wp.vec3i
    radius: float  # the search radius [m]
    query: float  # the search radius in cells of the narrowest axis (a HashGrid query's, in cell units)


@wp.func
def wrap_cell(c: int, d: int) -> int:
    """c modulo d, in [0, d)."""
    return (c % d + d) % d


@wp.func
def cell_of(x: wp.vec3, cells: Cells) -> wp.vec3i:
    """The cell of position x [m]."""
    q = wp.cw_mul(x - cells.lo, cells.inv_width)
    return wp.vec3i(wrap_cell(int(wp.floor(q[0])), cells.dims[0]), wrap_cell(int(wp.floor(q[1])), cells.dims[1]),
                    wrap_cell(int(wp.floor(q[2])), cells.dims[2]))


@wp.func
def cell_index(c: wp.vec3i, cells: Cells) -> int:
    """Linear index of cell c: z slowest, x fastest."""
    return (c[2] * cells.dims[1] + c[1]) * cells.dims[0] + c[0]
