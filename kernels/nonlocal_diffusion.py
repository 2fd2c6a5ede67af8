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
"""

import warp as wp

from warpsph.kernels.geometry import Box, minimum_image

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

INTERIOR = 0
DIRICHLET = 1
NEUMANN = 2


@wp.func
def nonlocal_pair_weight(r_ij: wp.vec3, grad_w: wp.vec3, k_i: float, k_j: float, volume: float) -> float:
    """Seed, nonlocal operator: V_j (k_i + k_j) (r_ij . grad W_ij) / r_ij^2 (negative)."""
    return volume * (k_i + k_j) * wp.dot(r_ij, grad_w) / wp.dot(r_ij, r_ij)


def make_nonlocal_kernels(*, shape, shape_dq):
    """(diffusion_rate, operator_moment) kernels for one smoothing kernel."""

    @wp.func
    def kernel_gradient(r_ij: wp.vec3, r: float, support: float, w_norm: float) -> wp.vec3:
        return (w_norm / (support * r) * wp.static(shape_dq)(r / support)) * r_ij

    @wp.kernel(module="unique", enable_backward=False)
    def diffusion_rate(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32),
                       x: wp.array(dtype=wp.vec3), kind: wp.array(dtype=wp.int32), k: wp.array(dtype=float),
                       c: wp.array(dtype=float), mirror: wp.array(dtype=wp.int32), offset: wp.array(dtype=float),
                       source: wp.array(dtype=float), box: Box, support: float, w_norm: float, volume: float,
                       scale: float, dcdt: wp.array(dtype=float)):
        # seed, nonlocal boundary-value problem: dc/dt = L c + f (Neumann source) + s(x)
        i = wp.tid()
        if kind[i] != INTERIOR:
            return
        xi = x[i]
        rate = source[i]
        for m in range(nbr_count[i]):
            j = nbr[m, i]
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if r >= support:
                continue
            w = scale * nonlocal_pair_weight(r_ij, kernel_gradient(r_ij, r, support, w_norm), k[i], k[j], volume)
            if kind[j] == NEUMANN:
                # mirror ghost: c_j = c(mirror of x_j across the face) + f (x_j - x_mirror) . n
                rate += w * (c[i] - (c[mirror[j]] + offset[j]))
            else:
                rate += w * (c[i] - c[j])
        dcdt[i] = rate

    @wp.kernel(module="unique", enable_backward=False)
    def operator_moment(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32),
                        x: wp.array(dtype=wp.vec3), box: Box, support: float, w_norm: float, volume: float,
                        dim: float, moment: wp.array(dtype=float)):
        # -(1/(2d)) sum_j V_j 2 (r_ij . grad W_ij) r_ij^2 / r_ij^2: 1 when the quadrature of the
        # operator's second moment is exact (the seed's quadrature error C2 (Delta/h) on a lattice)
        i = wp.tid()
        xi = x[i]
        s = float(0.0)
        for m in range(nbr_count[i]):
            r_ij = minimum_image(xi - x[nbr[m, i]], box)
            r = wp.length(r_ij)
            if r < support:
                s -= volume * wp.dot(r_ij, kernel_gradient(r_ij, r, support, w_norm))
        moment[i] = s / dim

    return diffusion_rate, operator_moment


@wp.kernel
def euler_step(c: wp.array(dtype=float), dcdt: wp.array(dtype=float), kind: wp.array(dtype=wp.int32),
               g_steady: wp.array(dtype=float), g_decay: wp.array(dtype=float), decay_rate: float, t_new: float,
               dt: float):
    """Interior: c += dt dc/dt; Dirichlet layer: c = g(x, t) = g_steady + exp(-lambda t) g_decay."""
    i = wp.tid()
    if kind[i] == INTERIOR:
        c[i] = c[i] + dt * dcdt[i]
    elif kind[i] == DIRICHLET:
        c[i] = g_steady[i] + wp.exp(-decay_rate * t_new) * g_decay[i]
