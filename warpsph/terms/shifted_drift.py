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
def shift_begin(o: Any, i: int, s: Any, m: Any, c: Any):
    o.du_i = s.shift_velocity[i]
    return o


@wp.func
def shift_stress(o: Any, p: Any, s: Any, m: Any, c: Any):
    # (1 / rho) div(rho v (x) du): Adami et al. 2013, eq. 18 (du_j = 0 for a solid)
    weights = shift_stress_weights(o.rho_i * wp.dot(o.du_i, p.grad_w),
                                   s.rho[p.j] * wp.dot(s.shift_velocity[p.j], p.grad_w), o.inv_ni, p.inv_nj, o.inv_mi)
    o.acc += weights[0] * o.vi
    o.acc += weights[1] * neighbour_v(s, p.j)
    return o


@wp.func
def shifted_drift(i: int, s: Any, m: Any, c: Any, du: wp.vec3):
    """x += dt (v + du) of a fluid particle, keeping du for the next force pass; x += dt v of a solid."""
    if m.phase_solid[s.phase[i]] != 0:
        du = wp.vec3(0.0)
    s.shift_velocity[i] = du
    move(i, s, m, c, s.v[i] + du)
