"""Nonlocal diffusion with volume constraints (seed: "Non-local operator" and "Non-local
boundary-value problems", after Du, Lehoucq and Tartakovsky 2015).

    L c(x) = integral over Omega and Gamma_d of (k(x) + k(y)) (c(y) - c(x)) (x - y)/|x - y|^2 . grad_y W(x - y) dy

(the seed writes the gradient of W(x - y) with respect to y; with the gradient at x the sign of
the integrand flips). Discretised with the particles' volumes V_j:

    L c_i = sum_j V_j (k_i + k_j) (c_i - c_j) (r_ij . grad_i W_ij) / r_ij^2,   r_ij = x_i - x_j,

the Brookshaw form, which tends to div(k grad c). Particles of the Dirichlet layer Gamma_d carry
c = g. The Neumann layer Gamma_n is outside the integral; the imposed normal derivative
dc/dn = f enters as the source term, the missing part of the integral with c on Gamma_n taken
from the mirror image across the face (x_m), c_j = c(x_m) + f n . (x_j - x_m): an even
reflection, second order along and across the face. With f = 0 on a lattice aligned with the
face the mirror is a particle; with disorder it is the particle of the mirrored lattice site.

The hooks below make the passes of kernels.passes over a problem's particles (``particles``: x, kind, k,
c, mirror, offset, source, dcdt, g_steady, g_decay) and constants (``constants``: kernel, box, volume,
scale, dim, decay_rate).
"""

from typing import Any

import warp as wp

from warpsph.kernels.integrate import euler
from warpsph.kernels.smoothing import kernel_gradient

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

INTERIOR = 0
DIRICHLET = 1
NEUMANN = 2


@wp.func
def nonlocal_pair_weight(r_ij: wp.vec3, grad_w: wp.vec3, k_i: float, k_j: float, volume: float) -> float:
    """Seed, nonlocal operator: V_j (k_i + k_j) (r_ij . grad W_ij) / r_ij^2 (negative)."""
    return volume * (k_i + k_j) * wp.dot(r_ij, grad_w) / wp.dot(r_ij, r_ij)


@wp.func
def interior(i: int, particles: Any, constants: Any) -> bool:
    return particles.kind[i] == INTERIOR


@wp.func
def rate_begin(i: int, particles: Any, constants: Any, control: Any):
    return particles.source[i]


@wp.func
def rate_pair(sums: float, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
    # seed, nonlocal boundary-value problem: dc/dt = L c + f (Neumann source) + s(x)
    grad_w = kernel_gradient(r_ij, r, constants.kernel)
    w = constants.scale * nonlocal_pair_weight(r_ij, grad_w, particles.k[i], particles.k[j], constants.volume)
    c_j = particles.c[j]
    if particles.kind[j] == NEUMANN:  # mirror ghost: c_j = c(mirror of x_j across the face) + f (x_j - x_mirror) . n
        c_j = particles.c[particles.mirror[j]] + particles.offset[j]
    return sums + w * (particles.c[i] - c_j)


@wp.func
def rate_finish(sums: float, i: int, particles: Any, constants: Any, control: Any, out: Any):
    particles.dcdt[i] = sums


@wp.func
def moment_begin(i: int, particles: Any, constants: Any, control: Any):
    return float(0.0)


@wp.func
def moment_pair(sums: float, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
    # -(1/(2d)) sum_j V_j 2 (r_ij . grad W_ij) r_ij^2 / r_ij^2: 1 when the quadrature of the
    # operator's second moment is exact (the seed's quadrature error C2 (Delta/h) on a lattice)
    return sums - constants.volume * wp.dot(r_ij, kernel_gradient(r_ij, r, constants.kernel))


@wp.func
def moment_finish(sums: float, i: int, particles: Any, constants: Any, control: Any, out: Any):
    out.values[i] = sums / constants.dim


@wp.func
def update(i: int, particles: Any, constants: Any, control: Any):
    """Interior: c += dt dc/dt; Dirichlet layer: c = g(x, t) = g_steady + exp(-lambda t) g_decay at
    the new time t = step dt (the clock has advanced)."""
    if particles.kind[i] == INTERIOR:
        particles.c[i] = euler(particles.c[i], particles.dcdt[i], control.dt[0])
    elif particles.kind[i] == DIRICHLET:
        t = float(control.step[0]) * control.dt[0]
        particles.c[i] = particles.g_steady[i] + wp.exp(-constants.decay_rate * t) * particles.g_decay[i]
