"""Measurements of fluctuating hydrodynamics on particle data (host side, numpy).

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
