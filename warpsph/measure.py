"""Measurements on particle data (host side, numpy): of fluctuating hydrodynamics (temperature,
normality, Fourier modes, structure factors, decay rates) and of interfaces (interface points,
circle fits, contact angles, Laplace jumps, the normal pressure across a flat one).

Fourier modes are particle sums f(k) = N^-1/2 sum_j f_j exp(-i k . x_j) over the periodic box's
wavevectors k = 2 pi (n_x/L_x, n_y/L_y, n_z/L_z); with this normalisation a field of independent
particle values of variance s^2 has S(k) = <|f(k)|^2> = s^2 at every k != 0.
"""

import math

import numpy as np


def kinetic_temperature(mass, v, dim: int) -> np.ndarray:
    """m <(v_a - <v_a>)^2> per component a [J], with the N/(N-1) correction for the fixed mean."""
    v = np.asarray(v, dtype=np.float64)[..., :dim]
    n = v.shape[-2]
    dv = v - v.mean(axis=-2, keepdims=True)
    m = np.asarray(mass, dtype=np.float64)[:, None]
    return (m * dv**2).mean(axis=-2).reshape(-1, dim).mean(axis=0) * n / (n - 1)


def layer_temperatures(distance, v, mass, kT: float, dim: int, edges) -> np.ndarray:
    """m <v_a^2> / kB T of the particles in each layer edges[k] <= distance < edges[k + 1], per frame
    and component: (frames, layers, dim). ``distance`` (frames, N) [m] to the wall (NaN leaves a
    particle out), v (frames, N, 3) [m/s], mass (N,) [kg]; no mean is taken out (the fluid is at
    rest next to fixed walls)."""
    v = np.asarray(v, dtype=np.float64)[..., :dim]
    energy = np.asarray(mass, dtype=np.float64)[None, :, None] * v ** 2 / kT
    out = np.full((len(v), len(edges) - 1, dim), np.nan)
    for k in range(len(edges) - 1):
        inside = (distance >= edges[k]) & (distance < edges[k + 1])
        count = inside.sum(axis=1)
        out[:, k] = np.where(count[:, None] > 0, (energy * inside[..., None]).sum(axis=1) /
                             np.maximum(count, 1)[:, None], np.nan)
    return out


def block_mean(series, blocks: int = 10) -> tuple:
    """(mean, standard error) over axis 0 of a correlated time series, the error from the scatter of
    the means of ``blocks`` consecutive blocks."""
    series = np.asarray(series, dtype=np.float64)
    n = len(series) // blocks * blocks
    means = series[:n].reshape(blocks, n // blocks, *series.shape[1:]).mean(axis=1)
    return series[:n].mean(axis=0), means.std(axis=0, ddof=1) / np.sqrt(blocks)


def normality_ks(samples) -> tuple:
    """Kolmogorov-Smirnov test of standardised samples against N(0, 1): (D, p-value)."""
    x = np.sort(np.asarray(samples, dtype=np.float64).ravel())
    n = len(x)
    cdf = 0.5 * (1.0 + np.vectorize(math.erf)(x / math.sqrt(2.0)))
    d = max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n))
    lam = (math.sqrt(n) + 0.12 + 0.11 / math.sqrt(n)) * d  # Stephens (1970) small-n correction
    p = 2.0 * sum((-1) ** (k - 1) * math.exp(-2.0 * k * k * lam * lam) for k in range(1, 101))
    return float(d), float(min(max(p, 0.0), 1.0))


def wavevectors(box_lengths, dim: int, n_max: int) -> np.ndarray:
    """All k != 0 with integer components |n_a| <= n_max, one of each +-k pair; shape (K, 3)."""
    ranges = [range(-n_max, n_max + 1)] * dim + [range(1)] * (3 - dim)
    ks = []
    for n in np.array(np.meshgrid(*ranges, indexing="ij")).reshape(3, -1).T:
        first = next((c for c in n if c != 0), 0)
        if first > 0:  # keep one of k, -k
            ks.append(2 * np.pi * n / np.where(np.asarray(box_lengths) > 0, box_lengths, 1.0))
    return np.array(ks)


def fourier_modes(x, values, k) -> np.ndarray:
    """f(k) = N^-1/2 sum_j f_j exp(-i k . x_j) for each k (rows) and each frame (leading axes of x)."""
    x = np.asarray(x, dtype=np.float64)
    phase = np.exp(-1j * np.einsum("...nd,kd->...kn", x, k[:, :x.shape[-1]]))
    return np.einsum("...kn,...n->...k", phase, np.asarray(values, dtype=np.float64)) / math.sqrt(x.shape[-2])


def structure_factor(x, values, k) -> np.ndarray:
    """Static structure factor S(k) = <|f(k) - <f>(k)|^2> of a particle field, averaged over frames."""
    values = np.asarray(values, dtype=np.float64)
    modes = fourier_modes(x, values - values.mean(axis=-1, keepdims=True), k)
    return np.mean(np.abs(modes) ** 2, axis=tuple(range(modes.ndim - 1)))


def transverse_velocity_modes(x, v, k) -> np.ndarray:
    """Velocity component perpendicular to k (in the xy plane), as Fourier modes: (frames, K)."""
    t_hat = np.stack([-k[:, 1], k[:, 0]], axis=1) / np.linalg.norm(k, axis=1)[:, None]  # (K, 2)
    out = []
    for xf, vf in zip(x, v):
        xf = np.asarray(xf, dtype=np.float64)
        vt = np.asarray(vf, dtype=np.float64)[:, :2] @ t_hat.T  # (N, K)
        phase = np.exp(-1j * xf @ k[:, :xf.shape[1]].T)  # (N, K)
        out.append((phase * vt).sum(axis=0) / math.sqrt(len(xf)))
    return np.array(out)


def time_correlation(modes, max_lag: int) -> np.ndarray:
    """Normalised time correlation Re<f(t + s) f*(t)> / <|f|^2> for lags s = 0..max_lag (frames),
    averaged over time origins and over the modes (columns)."""
    modes = np.asarray(modes)
    c0 = np.mean(np.abs(modes) ** 2)
    return np.array([np.mean(np.real(modes[s:] * np.conj(modes[:len(modes) - s]))) / c0 for s in range(max_lag + 1)])


def fit_decay_rate(lags, corr, floor: float = 0.3) -> float:
    """Rate a of corr ~ b exp(-a t): least squares on log corr over lags 1, 2, ... while corr > floor.

    Lag 0 is left out and the prefactor b is free: in velocity Verlet the stored velocity carries
    half of the last random kick, so C(0) differs from the hydrodynamic part by O(lambda dt),
    which would bias a fit forced through C(0) = 1.
    """
    lags, corr = np.asarray(lags), np.asarray(corr)
    keep = np.cumprod(corr > floor).astype(bool)
    keep[0] = False
    if keep.sum() < 2:
        raise ValueError("fit_decay_rate: fewer than two lags above the floor; sample the modes more often")
    slope, _ = np.polyfit(lags[keep], np.log(corr[keep]), 1)
    return float(-slope)


# --- interfaces -------------------------------------------------------------------------------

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


def normal_pressure_profile(y, stress_nn, virial_nn, force_n, length: float, area: float, bins: int) -> np.ndarray:
    """P_N [Pa] in ``bins`` layers of equal width across a box periodic along the normal n (y in
    [0, length)): the Irving-Kirkwood normal pressure, each layer's kinetic part (stress_nn -
    virial_nn: Diagnostics.stress_parts) over its volume, and the pair forces'
    part averaged over the planes of the layer. Across a plane at y0 that part is the normal force
    of the pairs straddling it per area (Irving and Kirkwood's line between i and j, cut by the
    plane), which for antisymmetric pair forces is P(0) - sum_(y_i < y0) F_i,n / area (the force on
    the particles below the plane from those above); P(0) makes its mean over y the virial's,
    sum_i virial_nn / (area length), the integral of the line distribution."""
    y = np.asarray(y, dtype=np.float64)
    width = length / bins
    layer = np.minimum((y / width).astype(int), bins - 1)
    kinetic = np.bincount(layer, np.asarray(stress_nn) - np.asarray(virial_nn), bins) / (area * width)
    force_n = np.asarray(force_n, dtype=np.float64)
    below = np.concatenate([[0.0], np.cumsum(np.bincount(layer, force_n, bins))[:-1]])  # the layers under each
    inside = np.bincount(layer, force_n * ((layer + 1) * width - y) / width, bins)  # a layer's own, plane-averaged
    pairs = -(below + inside) / area
    return kinetic + pairs - pairs.mean() + float(np.sum(virial_nn)) / (area * length)


def convergence_order(ns, errors) -> float:
    """The order of convergence: the least-squares slope of -log(error) against log(n), n the
    particles across."""
    return float(-np.polyfit(np.log(ns), np.log(errors), 1)[0])
