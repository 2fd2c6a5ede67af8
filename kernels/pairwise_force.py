"""Pairwise-force SPH (Tartakovsky and Meakin 2005): the interaction force and its shape functions.

F_ij = s_ab phi(r_ij) r_ij / r_ij between particles of phases a and b closer than h_int
(phi > 0 repulsive). These are the only definitions of the shapes: the host evaluates the same
functions through ``evaluate_shape`` (warpsph.pairwise_parameters: the lambda integrals, s_ab).
"""

from functools import cache

import warp as wp

from warpsph.kernels.arithmetic import cosine, divide, exponential

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.func
def cosine_shape(q: float) -> float:
    """phi = cos(3 pi q / 2) at q = r / h_int <= 1 (seed, slide 18)."""
    if q > 1.0:
        return 0.0
    return cosine(4.71238898038469 * q)


@wp.func
def gaussian_shape(q: float) -> float:
    """Difference of gaussians at q = r / h_int <= 1, core eps0 = eps/2, eps = h_int/3, changing sign
    at q = 1/3: e^(3/2) exp(-18 q^2) - exp(-9 q^2 / 2) = u (e^(3/2) u^3 - 1), u = exp(-9 q^2 / 2)."""
    if q > 1.0:
        return 0.0
    u = exponential(-4.5 * q * q)
    return u * (4.4816890703380645 * u * u * u - 1.0)


@wp.func
def pairwise_force(s_ab: float, phi: float, r_ij: wp.vec3, r: float) -> wp.vec3:
    """Seed, slide 18: F_int(x_i, x_j) = s_ab phi(|x_i - x_j|) (x_i - x_j) / |x_i - x_j| [N]."""
    return divide(s_ab * phi, r) * r_ij


SHAPES = {"cosine": cosine_shape, "gaussian": gaussian_shape}


@cache
def evaluate_shape(shape: str):
    """A kernel out[k] = phi(q[k]) of the shape called ``shape``."""
    phi = SHAPES[shape]

    @wp.kernel(module="unique", enable_backward=False)
    def evaluate(q: wp.array(dtype=float), out: wp.array(dtype=float)):
        k = wp.tid()
        out[k] = wp.static(phi)(q[k])

    return evaluate
