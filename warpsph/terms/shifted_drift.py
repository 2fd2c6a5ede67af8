"""What the terms that shift the drift share (the transport velocity, particle shifting): fluid
particles drift at v + du; du is kept for the next force pass (``shift_velocity``), where the
continuity equation follows it and the momentum equation may take the extra stress of the shift,
(1/rho) div(rho v (x) du) (Adami, Hu and Adams 2013, eq. 18). No term of its own."""

from typing import Any

import warp as wp

from warpsph.kernels.fluid import shift_stress_weights
from warpsph.kernels.integrate import move
from warpsph.kernels.passes import neighbour_v
from warpsph.terms.base import Field

# du of the fluid's drift, v~ - v, set by the drift and read by the next force pass (0 for solids);
# checkpointed, so that a restart continues bit for bit
SHIFT_VELOCITY = Field("shift_velocity", wp.vec3, "m s-1", "the drift velocity less v of the last drift",
                       halo="drift")
SHIFT_SUMS = {"du_i": wp.vec3}  # the force pass's du of particle i (set by shift_begin)


@wp.func
def shift_begin(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.du_i = particles.shift_velocity[i]
    return sums


@wp.func
def shift_stress(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    # (1 / rho) div(rho v (x) du): Adami et al. 2013, eq. 18 (du_j = 0 for a solid)
    weights = shift_stress_weights(sums.rho_i * wp.dot(sums.du_i, pair.grad_w),
                                   particles.rho[pair.j] * wp.dot(particles.shift_velocity[pair.j], pair.grad_w),
                                   sums.inv_ni, pair.inv_nj, sums.inv_mi)
    sums.acc += weights[0] * sums.vi
    sums.acc += weights[1] * neighbour_v(particles, pair.j)
    return sums


@wp.func
def shifted_drift(i: int, particles: Any, constants: Any, control: Any, du: wp.vec3):
    """x += dt (v + du) of a fluid particle, keeping du for the next force pass; x += dt v of a solid."""
    if constants.phase_solid[particles.phase[i]] != 0:
        du = wp.vec3(0.0)
    particles.shift_velocity[i] = du
    move(i, particles, constants, control, particles.v[i] + du)
