"""The height of a fluid-fluid interface from the particles: fluid a's fraction smoothed onto a grid
and integrated across the interface.

c(x) = sum_(j in a) w(x - x_j) / sum_j w(x - x_j), w a gaussian of width s cut off at |x| = 3 s, on
columns one spacing apart (periodic across x, and z in 3D) and rows across a band round the
interface; the height of a column is the band's bottom plus the integral of c over the band. c is
1 in fluid a and 0 in fluid b whatever the density, so only the interface adds to the height, and
in the continuum it is the interface convolved with w along x (its modes times w's transform,
warpsph.capillary).
"""

import warp as wp

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.func
def periodic_offset(d: float, side: float) -> float:
    """The minimum image of the separation ``d`` on a periodic axis of length ``side``."""
    return d - side * wp.round(d / side)


@wp.kernel
def colour_fraction_sums(x: wp.array(dtype=wp.vec3), phase: wp.array(dtype=wp.int32), fluid_a: int, solid: int,
                         dx: float, n_x: int, n_z: int, y0: float, dy: float, n_rows: int, s: float,
                         a_sum: wp.array3d(dtype=float), all_sum: wp.array3d(dtype=float)):
    """Scatter each fluid particle's gaussian weight onto the grid: a_sum over fluid a, all_sum over
    both (columns at (i + 1/2) dx, rows at y0 + k dy)."""
    j = wp.tid()
    if phase[j] == solid:
        return
    p = x[j]
    reach = 3.0 * s
    k_lo = wp.max(int(wp.ceil((p[1] - reach - y0) / dy)), 0)
    k_hi = wp.min(int(wp.floor((p[1] + reach - y0) / dy)), n_rows - 1)
    if k_lo > k_hi:
        return
    span = int(wp.ceil(reach / dx))
    i_c = int(wp.floor(p[0] / dx))
    m_c = int(wp.floor(p[2] / dx))
    m_span = wp.where(n_z > 1, span, 0)
    is_a = phase[j] == fluid_a
    for di in range(-span, span + 1):
        i = (i_c + di) % n_x
        i = wp.where(i < 0, i + n_x, i)
        ox = periodic_offset((float(i) + 0.5) * dx - p[0], float(n_x) * dx)
        for dm in range(-m_span, m_span + 1):
            m = (m_c + dm) % n_z
            m = wp.where(m < 0, m + n_z, m)
            oz = wp.where(n_z > 1, periodic_offset((float(m) + 0.5) * dx - p[2], float(n_z) * dx), 0.0)
            lateral = ox * ox + oz * oz
            if lateral > reach * reach:
                continue
            for k in range(k_lo, k_hi + 1):
                oy = y0 + float(k) * dy - p[1]
                r2 = lateral + oy * oy
                if r2 > reach * reach:
                    continue
                w = wp.exp(-r2 / (2.0 * s * s))
                wp.atomic_add(all_sum, i, m, k, w)
                if is_a:
                    wp.atomic_add(a_sum, i, m, k, w)
