"""Navier partial slip on solid bodies: tau . n = beta v_t and v . n = 0 on the surface, with the
slip length l = mu / beta a property of each body (``Body.slip``: 0 no slip, inf free slip).

Pan, Bao and Tartakovsky (2014, J. Comput. Phys. 259, 242) turn the Robin condition into a
volumetric force on the fluid near the wall, the continuous boundary force -beta v_w delta_S with
delta_S = 2 sum_j V_j (-grad W_ij . n_j) over the solid particles j (the fluid side carries the
whole of the diffuse delta: the sum integrates to 1/2 across it). Here v_w, the fluid's velocity
on the surface, is extrapolated from v_i by the Robin condition itself, v_w = l v_i / (l + d_i),
with d_i the distance of i to j's tangent plane; then beta v_w = mu v_i / (l + d_i) stays finite
as l -> 0, and pair j's share is the friction gamma_ij (d_i + d_j) / (d_i + l) on the tangential
velocity relative to the body (kernels/fluid.py: navier_friction_ratio), with the profile's
curvature carried as the no-slip ghost carries it (navier_curvature_flow). On a slip wall this
force replaces the no-slip ghost on the tangential velocity; the normal velocity keeps the ghost
(v . n = 0 is a no-slip condition on the normal component). At l = 0 both are the pair friction
of the no-slip wall of warpsph.terms.walls (up to rounding: l = 1e-9 H gives the no-slip
channel's errors, tests/test_slip.py).

Time step: the tangential rate is at most the no-slip rate, and each part of the wall friction of
a fluid particle, normal and tangential, is capped on its own (walls.WALL_RATE_CAP) whatever l
is: a small l forces no small step, and the stiff normal ghost of a particle close to a curved
wall leaves its tangential friction as it is. The friction gets its noise partner from the pair
noise, per direction: sqrt(2 kB T / dt) (sqrt(a) xi_n n + sqrt(b) xi_t) for the normal and
tangential frictions a and b, each times the square root of its cap.

On a curved wall the Laplacian form of the viscous term needs the flux mu dv_t/dn = mu (1 / l +
kappa) v_t, kappa the surface's curvature along v_t (kernels/fluid.py: navier_inverse_slip): each
principal direction of the surface at j (``wall_tangent``, ``wall_curvature``) takes l_eff = l /
(1 + kappa l). Not yet right on curved walls at large l: fluid in rigid rotation inside a
free-slip container slows down near the wall, and more at a finer resolution (tests/test_slip.py);
the cause is not found (the normal ghost, taken against each solid particle's own plane, is a
part of it).
"""

import math
from functools import cache
from typing import Any

import warp as wp

from warpsph.kernels.arithmetic import root
from warpsph.kernels.fluid import (NAVIER_INVERSE_SLIP_MAX, ghost_friction_ratio, navier_curvature_flow,
                                   navier_friction_ratio, navier_inverse_slip)
from warpsph.terms.base import Field

# the solid particles' fields of a model with slip (warpsph.geometry.surface_curvature)
SLIP_FIELDS = (Field("wall_tangent", wp.vec3, "", "a solid particle's first principal direction of its body's surface"),
               Field("wall_curvature", wp.vec2, "1/m", "the principal curvatures of the surface there (> 0: convex)"))


def inverse_slip(slip: float) -> float:
    """1 / l [1/m] of a slip length l [m]: 0 at free slip, NAVIER_INVERSE_SLIP_MAX at no slip."""
    if math.isinf(slip):
        return 0.0
    return min(1.0 / slip, NAVIER_INVERSE_SLIP_MAX) if slip > 0 else NAVIER_INVERSE_SLIP_MAX


@cache
def navier_pair(thermal: bool):
    """The pair hook of a wall with slip: the normal friction a n n, summed into i's wall_rate,
    wall_flow and (``thermal``) wall_noise, and the tangential friction b1 t1 t1 + b2 t2 t2 along
    the principal directions of the surface at j, each with its l_eff, with the ghost's reference
    flow, summed into wall_rate_t, wall_flow_t and wall_noise_t (each part has its own rate cap,
    warpsph.terms.walls)."""

    @wp.func(name=f"navier_wall_pair_{int(thermal)}")
    def pair(sums: Any, pair: Any, constants: Any):
        n = pair.wall_n
        gamma = pair.wall_gamma
        a = gamma * ghost_friction_ratio(pair.wall_di, pair.wall_dj)  # the normal part: the no-slip ghost
        nn = wp.outer(n, n)
        sums.wall_rate += a * nn
        v_body = sums.vi - pair.v_ij
        sums.wall_flow += (a * wp.dot(v_body, n)) * n
        # the tangential part along the principal directions t1, t2 of the surface at j (t2 = 0 in 2D)
        t1 = pair.wall_t1
        t2 = wp.cw_mul(wp.cross(n, t1), constants.axes)
        s1 = navier_inverse_slip(pair.wall_inv_slip, pair.wall_kappa[0], pair.wall_di)
        s2 = navier_inverse_slip(pair.wall_inv_slip, pair.wall_kappa[1], pair.wall_di)
        b1 = gamma * navier_friction_ratio(pair.wall_di, pair.wall_dj, s1)
        b2 = gamma * navier_friction_ratio(pair.wall_di, pair.wall_dj, s2)
        sums.wall_rate_t += b1 * wp.outer(t1, t1) + b2 * wp.outer(t2, t2)
        nu = constants.walls.phase_nu[sums.phase_i]
        sums.wall_flow_t += (b1 * wp.dot(v_body, t1)) * t1 + (b2 * wp.dot(v_body, t2)) * t2 + gamma * (
            navier_curvature_flow(pair.wall_di, pair.wall_dj, s1, wp.dot(pair.wall_drive, t1) * t1, nu)
            + navier_curvature_flow(pair.wall_di, pair.wall_dj, s2, wp.dot(pair.wall_drive, t2) * t2, nu))
        if wp.static(thermal):
            xi = wp.cw_mul(wp.vec3(pair.xi[0], pair.xi[1], pair.xi[2]), constants.axes)
            sums.wall_noise += (pair.sign * root(a) * wp.dot(xi, n)) * n
            # (a driving wall, b < 0, is not dissipative: it has no noise)
            sums.wall_noise_t += pair.sign * ((root(wp.max(b1, 0.0)) * wp.dot(xi, t1)) * t1
                                        + (root(wp.max(b2, 0.0)) * wp.dot(xi, t2)) * t2)
        return sums

    return pair
