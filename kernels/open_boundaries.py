"""The mathematics of open boundaries (warpsph.terms.open_boundaries): the inflow's velocity
profile, the parking sites of the free particles, a free particle's thermal velocity on entry."""

import warp as wp

from warpsph.kernels.philox import RoundKeys, pair_noise

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

OPEN_NOISE_STREAM = 7  # the Philox stream of an entering particle's thermal velocity (0: the pair noise)


@wp.func
def inflow_speed(y: float, width: float, mean: float, parabolic: int) -> float:
    """u(y) of the inflow across a channel 0 < y < width of mean speed ``mean`` [m/s]: uniform, or
    the Poiseuille profile 6 U y (W - y) / W^2 (``parabolic``)."""
    if parabolic != 0:
        s = wp.clamp(y / width, 0.0, 1.0)
        return 6.0 * mean * s * (1.0 - s)
    return mean


@wp.func
def parking_site(k: int, origin: wp.vec3, spacing: float, rows: int) -> wp.vec3:
    """Site k of the free particles' parking lattice: rows along y, then columns along x, each
    ``spacing`` [m] apart (more than a list's radius: a parked particle has no neighbour)."""
    return origin + spacing * wp.vec3(float(k // rows), float(k % rows), 0.0)


@wp.func
def thermal_velocity(pid: int, step: int, speed: float, axes: wp.vec3, keys: RoundKeys) -> wp.vec3:
    """An entering particle's thermal velocity: zero-mean components of variance ``speed``^2 = kB T / m
    along the ``axes`` of the run (Philox, keyed by the particle's id and the step)."""
    xi = pair_noise(pid, pid, step, OPEN_NOISE_STREAM, keys)
    return speed * wp.cw_mul(wp.vec3(xi[0], xi[1], xi[2]), axes)
