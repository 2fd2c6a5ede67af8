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

The lambda integrals are computed here by Gauss-Legendre quadrature, not typed in.
"""

from dataclasses import dataclass
import math

import numpy as np

from warpsph.params import ParameterError


def cosine_shape(z, h_int: float):
    """phi(z) = cos(3 pi z / (2 h_int)) for z <= h_int: repulsive below h_int/3, attractive beyond."""
    z = np.asarray(z, dtype=np.float64)
    return np.where(z <= h_int, np.cos(1.5 * math.pi * z / h_int), 0.0)


def gaussian_shape(z, h_int: float, width_ratio: float = 0.5):
    """A difference of gaussians, repulsive core eps0 = width_ratio eps and attractive eps = h_int/3,
    with the core amplitude set so phi changes sign at h_int/3 as the cosine does."""
    z = np.asarray(z, dtype=np.float64)
    eps = h_int / 3.0
    eps0 = width_ratio * eps
    z0 = h_int / 3.0
    amp = math.exp(-z0**2 / (2 * eps**2)) / math.exp(-z0**2 / (2 * eps0**2))
    return np.where(z <= h_int, amp * np.exp(-z**2 / (2 * eps0**2)) - np.exp(-z**2 / (2 * eps**2)), 0.0)


SHAPES = {"cosine": cosine_shape, "gaussian": gaussian_shape}


def shape_moment(shape: str, p: int, h_int: float) -> float:
    """lambda_p = integral_0^h_int z^p phi(z) dz, by 64-point Gauss-Legendre on each third of
    [0, h_int] (exact to round-off for these smooth shapes)."""
    nodes, weights = np.polynomial.legendre.leggauss(64)
    total = 0.0
    for a, b in ((0, 1 / 3), (1 / 3, 2 / 3), (2 / 3, 1)):
        z = h_int * (a + (b - a) * (nodes + 1) / 2)
        total += np.sum(h_int * (b - a) / 2 * weights * z**p * SHAPES[shape](z, h_int))
    return float(total)


@dataclass(frozen=True)
class PairwiseForces:
    """Strengths s_ab [N] of a two-fluid system with a solid, and what they imply."""

    s: np.ndarray  # (phases, phases), phase order (a, b, solid)
    bulk_pressure: float  # pairwise-force pressure of a bulk fluid [Pa]
    sigma: float  # surface tension it produces [N/m in 3D, N in 2D]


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
    return PairwiseForces(s=s, bulk_pressure=bulk, sigma=sigma)


def interfacial_tension(s: np.ndarray, n: np.ndarray, h_int: float, dim: int, shape: str = "cosine") -> np.ndarray:
    """sigma_ab = T_aa + T_bb - 2 T_ab for every pair of phases (the inverse of pairwise_strengths)."""
    c, lam = ((math.pi / 8), shape_moment(shape, 4, h_int)) if dim == 3 else ((1 / 3), shape_moment(shape, 3, h_int))
    T = -c * np.outer(n, n) * s * lam
    d = np.diag(T)
    return d[:, None] + d[None, :] - 2 * T


def interface_points(x: np.ndarray, phase: np.ndarray, a: int, b: int, dx: float) -> np.ndarray:
    """Midpoints of the nearest-neighbour pairs (closer than 1.5 dx) of a particle of phase a and
    one of phase b: points on the a-b interface (no periodic images). The pairs are found by
    binning into cells of 1.5 dx, so the cost is O(N log N)."""
    xa, xb = x[phase == a], x[phase == b]
    if not len(xa) or not len(xb):
        return np.zeros((0, x.shape[1]))
    reach = 1.5 * dx
    lo = np.minimum(xa.min(axis=0), xb.min(axis=0))
    cell_a = np.floor((xa - lo) / reach).astype(np.int64)
    cell_b = np.floor((xb - lo) / reach).astype(np.int64)
    span = np.maximum(cell_a.max(axis=0), cell_b.max(axis=0)) + 3  # cells per axis, with a margin
    strides = np.cumprod(np.concatenate([[1], span[:-1]]))
    key_b = (cell_b + 1) @ strides
    order = np.argsort(key_b)
    sorted_b = key_b[order]
    points = []
    for offset in np.array(np.meshgrid(*[[-1, 0, 1]] * x.shape[1], indexing="ij")).reshape(x.shape[1], -1).T:
        key_a = (cell_a + 1 + offset) @ strides
        first, last = np.searchsorted(sorted_b, key_a, "left"), np.searchsorted(sorted_b, key_a, "right")
        count = last - first
        i = np.repeat(np.arange(len(xa)), count)  # every a particle with each b particle of the cell
        j = order[np.repeat(first - np.cumsum(count) + count, count) + np.arange(count.sum())]
        d = xa[i] - xb[j]
        close = np.sum(d * d, axis=1) < reach**2
        points.append(xa[i[close]] - 0.5 * d[close])
    return np.concatenate(points)


def fit_circle(points: np.ndarray) -> tuple:
    """Least-squares circle (sphere) through points (Kasa's algebraic fit): |x|^2 = 2 c.x + k,
    R^2 = k + |c|^2. Returns (centre, radius)."""
    a = np.column_stack([2 * points, np.ones(len(points))])
    sol, *_ = np.linalg.lstsq(a, np.sum(points**2, axis=1), rcond=None)
    centre = sol[:-1]
    return centre, float(np.sqrt(sol[-1] + centre @ centre))


def contact_angle(x: np.ndarray, phase: np.ndarray, a: int, b: int, dx: float, wall_y: float, exclude: float,
                  period: float) -> float:
    """Static contact angle [degrees] of a drop of phase a on the wall y = wall_y: a circle (sphere,
    x of shape (N, 3) in 3D) fitted to the a-b interface points higher than wall_y + exclude (the
    layer next to the wall, where the wall forces bend the interface, is left out), cut with the
    wall plane: cos(theta) = (wall_y - y_c) / R, measured inside fluid a. The lateral axes are
    periodic with ``period`` [m]; the drop must not span it."""
    x = x.copy()
    for axis in [0, 2][:x.shape[1] - 1]:  # the drop away from the periodic seam
        x[:, axis] = (x[:, axis] - x[phase == a, axis].mean() + 0.5 * period) % period
    pts = interface_points(x, phase, a, b, dx)
    pts = pts[pts[:, 1] > wall_y + exclude]
    if len(pts) < 8:
        raise ValueError(f"only {len(pts)} interface points above the wall layer: the drop has spread flat or left")
    centre, radius = fit_circle(pts)
    return math.degrees(math.acos(np.clip((wall_y - centre[1]) / radius, -1.0, 1.0)))


def laplace_jump(x: np.ndarray, phase: np.ndarray, n: np.ndarray, stress: np.ndarray, dim: int, dx: float,
                 band: float, box_length: float) -> tuple:
    """Pressure jump [Pa] across the interface of a drop of phase 0 in a periodic square (cubic) box
    of side ``box_length``, and the drop's equivalent radius R [m] (the radius of a disk or ball of
    its particles' area or volume, 1/n each). The mechanical pressure of a region is
    sum_i tr(stress_i) / (d sum_i 1/n_i) (``Solver.particle_stress``) over the particles inside
    R - band and outside R + band, ``band`` covering the interface."""
    inside = phase == 0
    volume = float(np.sum(1.0 / n[inside]))
    radius = math.sqrt(volume / math.pi) if dim == 2 else (3 * volume / (4 * math.pi)) ** (1 / 3)
    d = x[:, :dim] - x[inside, :dim].mean(axis=0)
    d -= box_length * np.round(d / box_length)
    r = np.sqrt(np.sum(d * d, axis=1))
    trace = stress.sum(axis=1)

    def pressure(sel):
        return float(trace[sel].sum() / (dim * np.sum(1.0 / n[sel])))

    return pressure(r < radius - band) - pressure(r > radius + band), radius
