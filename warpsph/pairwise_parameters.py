"""Pairwise-force SPH (PF-SPH) parameters from surface tension and contact angle.

Tartakovsky and Meakin (2005), Tartakovsky and Panchenko (2016); the seed's slides 18-22.
Particles of phases a and b at distance r < h_int interact with F_ij = s_ab phi(r) r_ij / r
(phi > 0 repulsive). With uniform number densities n_a, n_b up to a flat interface (pair
correlation 1), the specific interfacial energy is

    T_ab = -(pi/8) n_a n_b s_ab lambda_4      (3D),    T_ab = -(1/3) n_a n_b s_ab lambda_3      (2D),

lambda_p = integral_0^h_int z^p phi(z) dz, and the surface tension sigma_ab = T_aa + T_bb - 2 T_ab.
Young's law sigma_ab cos(theta_0) = sigma_sb - sigma_sa, with sigma_sa = T_ss + T_aa - 2 T_sa,
gives, for fluids of equal n and s_aa = s_bb, s_sa - s_sb = s_aa cos(theta_0) n / n_s (1 - r_ab),
r_ab = s_ab / s_aa; the seed's choice (slide 19) splits it symmetrically:
s_sa = s_aa (1 + cos(theta_0)/2) n/n_s, s_sb = s_aa (1 - cos(theta_0)/2) n/n_s. From
sigma = 2 T_aa (1 - r_ab) (fluids alike): s_aa = sigma / (2 c n^2 |lambda| (1 - r_ab)), c = pi/8
(3D) or 1/3 (2D), lambda = lambda_4 (3D) or lambda_3 (2D).

The bulk pressure the pairwise force adds (virial, repulsive F > 0):
p_int = n^2/(2 d) integral r F(r) d^d r = (2 pi / 3) n^2 s lambda_3 (3D), (pi / 2) n^2 s lambda_2
(2D). (The seed's 2D slide has the opposite sign: its convention counts attraction positive.)

The scale of the pair energy, for the temperature dependence of sigma (Lei et al.'s
sigma(kB T) = sigma0 (1 - b (kB T / (n eps))^2)^2): eps = |integral U(r) d^d r| of the potential
of a like pair (F = -dU/dr, U(h_int) = 0), by parts (S_d / d) s_aa |lambda_d|: pi s |lambda_2| (2D),
(4 pi / 3) s |lambda_3| (3D). So n eps = 2 |p_int| / n and, with the thermal speed
v_T = (kB T / m)^(1/2) and the capillary speed v_c = (|p_int| / rho)^(1/2) (m n = rho),
kB T / (n eps) = v_T^2 / (2 v_c^2): the thermal speed reaches the capillary speed at 1/2.

The lambda integrals are computed here by Gauss-Legendre quadrature of the device's own shape
functions (kernels.pairwise_force), not typed in. Measurements of interfaces (contact angle, Laplace
jump) are in warpsph.measure.
"""

from dataclasses import dataclass
import math

import numpy as np
import warp as wp

from warpsph.kernels.pairwise_force import SHAPES, evaluate_shape
from warpsph.params import ParameterError


def shape_values(shape: str, z, h_int: float) -> np.ndarray:
    """phi(z / h_int) of the pairwise shape ``shape`` (kernels.pairwise_force, evaluated by Warp in
    float32 on its preferred device, as the solver does), 0 beyond h_int."""
    if shape not in SHAPES:
        raise ParameterError(f"parameter 'shape' = {shape!r} is not allowed: must be one of {', '.join(SHAPES)}")
    device = wp.get_preferred_device()
    q = wp.array(np.asarray(z, dtype=np.float64).ravel() / h_int, dtype=float, device=device)
    out = wp.zeros_like(q)
    wp.launch(evaluate_shape(shape), dim=q.shape[0], inputs=[q, out], device=device)
    return out.numpy().astype(np.float64).reshape(np.shape(z))


def shape_moment(shape: str, p: int, h_int: float) -> float:
    """lambda_p = integral_0^h_int z^p phi(z) dz, by 64-point Gauss-Legendre on each third of
    [0, h_int] (exact to round-off for these smooth shapes)."""
    nodes, weights = np.polynomial.legendre.leggauss(64)
    total = 0.0
    for a, b in ((0, 1 / 3), (1 / 3, 2 / 3), (2 / 3, 1)):
        z = h_int * (a + (b - a) * (nodes + 1) / 2)
        total += np.sum(h_int * (b - a) / 2 * weights * z**p * shape_values(shape, z, h_int))
    return float(total)


@dataclass(frozen=True)
class PairwiseForces:
    """Strengths s_ab [N] of a two-fluid system with a solid, and what they imply."""

    s: np.ndarray  # (phases, phases), phase order (a, b, solid)
    bulk_pressure: float  # pairwise-force pressure of a bulk fluid [Pa]
    sigma: float  # surface tension it produces [N/m in 3D, N in 2D]
    eps: float  # |integral of a like pair's potential over space| [J m^d]


def pairwise_strengths(*, sigma: float, theta0_deg: float, n: float, n_solid: float, h_int: float, dim: int,
                       shape: str = "cosine", ratio_ab: float = 1e-4) -> PairwiseForces:
    """s_ab for fluids a, b (number density n [1/m^d]) and a solid (n_solid) from the surface
    tension sigma and the static contact angle theta0 (measured in fluid a)."""
    if not sigma >= 0:
        raise ParameterError(f"parameter 'sigma' = {sigma!r} is not allowed: must be >= 0")
    if not 0.0 < theta0_deg < 180.0:
        raise ParameterError(f"parameter 'theta0' = {theta0_deg!r} degrees is not allowed: must be in (0, 180)")
    if shape not in SHAPES:
        raise ParameterError(f"parameter 'shape' = {shape!r} is not allowed: must be one of {', '.join(SHAPES)}")
    c, lam = ((math.pi / 8), shape_moment(shape, 4, h_int)) if dim == 3 else ((1 / 3), shape_moment(shape, 3, h_int))
    s_aa = sigma / (2 * c * n * n * abs(lam) * (1 - ratio_ab))
    cos0 = math.cos(math.radians(theta0_deg))
    s_sa = s_aa * (1 + 0.5 * cos0) * n / n_solid
    s_sb = s_aa * (1 - 0.5 * cos0) * n / n_solid
    s = np.array([[s_aa, ratio_ab * s_aa, s_sa],
                  [ratio_ab * s_aa, s_aa, s_sb],
                  [s_sa, s_sb, 0.0]])
    p_lam = shape_moment(shape, 3 if dim == 3 else 2, h_int)
    bulk = (2 * math.pi / 3) * n * n * s_aa * p_lam if dim == 3 else (math.pi / 2) * n * n * s_aa * p_lam
    eps = (4 * math.pi / 3 if dim == 3 else math.pi) * s_aa * abs(p_lam)
    return PairwiseForces(s=s, bulk_pressure=bulk, sigma=sigma, eps=eps)


def interfacial_tension(s: np.ndarray, n: np.ndarray, h_int: float, dim: int, shape: str = "cosine") -> np.ndarray:
    """sigma_ab = T_aa + T_bb - 2 T_ab for every pair of phases (the inverse of pairwise_strengths)."""
    c, lam = ((math.pi / 8), shape_moment(shape, 4, h_int)) if dim == 3 else ((1 / 3), shape_moment(shape, 3, h_int))
    T = -c * np.outer(n, n) * s * lam
    d = np.diag(T)
    return d[:, None] + d[None, :] - 2 * T
