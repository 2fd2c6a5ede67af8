"""Pairwise-force SPH (Tartakovsky and Meakin 2005): the interaction force and its shape functions.

F_ij = s_ab phi(r_ij) r_ij / r_ij between particles of phases a and b closer than h_int
(phi > 0 repulsive). The same shapes, and the parameters they imply, are in warpsph.multiphase.
"""

import warp as wp


@wp.func
def cosine_shape(r: float, h_int: float) -> float:
    """phi(r) = cos(3 pi r / (2 h_int)), r <= h_int (seed, slide 18)."""
    if r > h_int:
        return 0.0
    return wp.cos(4.71238898038469 * r / h_int)


@wp.func
def gaussian_shape(r: float, h_int: float) -> float:
    """Difference of gaussians, core eps0 = eps/2, eps = h_int/3, changing sign at h_int/3."""
    if r > h_int:
        return 0.0
    eps = h_int / 3.0
    eps0 = 0.5 * eps
    z0 = h_int / 3.0
    amp = wp.exp(-z0 * z0 / (2.0 * eps * eps) + z0 * z0 / (2.0 * eps0 * eps0))
    return amp * wp.exp(-r * r / (2.0 * eps0 * eps0)) - wp.exp(-r * r / (2.0 * eps * eps))


@wp.func
def pairwise_force(s_ab: float, phi: float, r_ij: wp.vec3, r: float) -> wp.vec3:
    """Seed, slide 18: F_int(x_i, x_j) = s_ab phi(|x_i - x_j|) (x_i - x_j) / |x_i - x_j| [N]."""
    return (s_ab * phi / r) * r_ij


SHAPES = {"cosine": cosine_shape, "gaussian": gaussian_shape}
