"""The simulation box: periodic minimum images and wrapping, as Warp functions."""

import warp as wp


@wp.struct
class Box:
    """Axis-aligned box [lo, hi) [m]; ``period`` is hi - lo on periodic axes and 0 elsewhere."""

    lo: wp.vec3
    hi: wp.vec3
    period: wp.vec3
    inv_period: wp.vec3  # 1 / period on periodic axes, 0 elsewhere


@wp.func
def minimum_image(d: wp.vec3, box: Box) -> wp.vec3:
    """Shortest periodic image of the separation d = x_i - x_j [m]. Rounded half to even (one
    instruction; half away from zero takes four): the two differ only for |d_a| = L_a / 2, where
    both images lie beyond every search radius (L_a >= 2 radii), so no pair changes."""
    n = wp.vec3(wp.rint(d[0] * box.inv_period[0]), wp.rint(d[1] * box.inv_period[1]),
                wp.rint(d[2] * box.inv_period[2]))
    return d - wp.cw_mul(n, box.period)


@wp.func
def wrap_periodic(x: wp.vec3, box: Box) -> wp.vec3:
    """Map x back into [lo, hi) along the periodic axes."""
    s = x - box.lo
    n = wp.vec3(wp.floor(s[0] * box.inv_period[0]), wp.floor(s[1] * box.inv_period[1]),
                wp.floor(s[2] * box.inv_period[2]))
    return x - wp.cw_mul(n, box.period)


@wp.func
def outside_box(x: wp.vec3, box: Box) -> bool:
    """True when x lies outside [lo, hi] along a non-periodic axis (or is not finite)."""
    for a in range(3):
        if box.period[a] == 0.0:
            if not (x[a] >= box.lo[a] and x[a] <= box.hi[a]):
                return True
        elif not wp.isfinite(x[a]):
            return True
    return False
