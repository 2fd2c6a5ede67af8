"""The modes of a nearly flat fluid-fluid interface: its height per column from the particles
(kernels/interface_height.py), its Fourier modes h_q = L^-(d-1) integral h(x) exp(-i q.x) dx,
corrected for the gaussian that smooths the height, and the autocorrelation time of a series."""

import math

import numpy as np
import warp as wp

from warpsph.kernels.interface_height import colour_fraction_sums

ROWS_PER_SPACING = 4  # rows of the grid across the band per particle spacing


def column_heights(x, phase, fluid_a: int, solid: int, dx: float, n_x: int, n_z: int, band: tuple,
                   s: float) -> np.ndarray:
    """The interface's height [m] in each column (n_x, n_z; n_z = 1 in 2D): band[0] plus the
    integral of fluid a's smoothed fraction over the band (band[0], band[1]) [m]; ``s`` the
    smoothing gaussian's width [m]. The band must lie in fluid a below and fluid b above."""
    dy = dx / ROWS_PER_SPACING
    n_rows = int(round((band[1] - band[0]) / dy)) + 1
    device = wp.get_preferred_device()  # a CUDA device where there is one (its machine may lack a C++ compiler)
    x = np.asarray(x, dtype=np.float32)
    x = np.concatenate([x, np.zeros((len(x), 3 - x.shape[1]), np.float32)], axis=1) if x.shape[1] < 3 else x
    sums = [wp.zeros((n_x, n_z, n_rows), dtype=float, device=device) for _ in range(2)]
    wp.launch(colour_fraction_sums, dim=len(x), device=device,
              inputs=[wp.array(np.ascontiguousarray(x), dtype=wp.vec3, device=device),
                      wp.array(np.asarray(phase, dtype=np.int32), dtype=wp.int32, device=device), fluid_a, solid,
                      dx, n_x, n_z, band[0], dy, n_rows, s, *sums])
    a_sum, all_sum = (a.numpy().astype(np.float64) for a in sums)
    if np.any(all_sum <= 0):
        raise ValueError("column_heights: a grid point of the band has no fluid particle within 3 s")
    fraction = a_sum / all_sum
    # the trapezoidal rule over the rows
    return band[0] + dy * (fraction.sum(axis=2) - 0.5 * (fraction[:, :, 0] + fraction[:, :, -1]))


def wavevectors(n_x: int, dim: int, dx: float) -> tuple:
    """(indices, q): the modes of a periodic n_x (by n_x in 3D) grid, one of each +-q pair, q != 0:
    their FFT indices and wavevectors [1/m] (q_x, q_z)."""
    side = n_x * dx
    k = np.fft.fftfreq(n_x, 1.0 / n_x).astype(int)
    if dim == 2:
        keep = np.nonzero(k > 0)[0]
        return (keep, np.zeros_like(keep)), np.stack([2 * math.pi * k[keep] / side, np.zeros(len(keep))], axis=1)
    ix, iz = np.meshgrid(np.arange(n_x), np.arange(n_x), indexing="ij")
    kx, kz = k[ix], k[iz]
    half = (kz > 0) | ((kz == 0) & (kx > 0))
    return (ix[half], iz[half]), 2 * math.pi * np.stack([kx[half], kz[half]], axis=1) / side


def height_modes(heights: np.ndarray, indices: tuple) -> np.ndarray:
    """h_q [m] of column heights (n_x, n_z) at the FFT ``indices``: L^-(d-1) sum h dx^(d-1) exp(-i q.x)
    (a phase apart, which |h_q| does not see)."""
    return np.fft.fft2(heights)[indices] / heights.size


def smoothing_transfer(q: np.ndarray, s: float, dim: int) -> np.ndarray:
    """W(q) of the height's gaussian of width s [m], cut off at 3 s: the continuum height is the
    interface convolved with it, so each measured mode is W(q) times the interface's."""
    u = np.linspace(-3 * s, 3 * s, 601)
    grid = np.meshgrid(*([u] * dim), indexing="ij")
    r2 = sum(g ** 2 for g in grid)
    w = np.where(r2 <= (3 * s) ** 2, np.exp(-r2 / (2 * s * s)), 0.0)
    marginal = w.sum(axis=tuple(range(1, dim)))  # integrated over y (and z)
    q = np.atleast_2d(q)
    along = np.linalg.norm(q, axis=1)  # w is isotropic: the transform depends on |q| only
    return (np.cos(np.outer(along, u)) @ marginal) / marginal.sum()


def autocorrelation_time(series) -> float:
    """The integrated autocorrelation time [samples] of a series, 1/2 + sum_(t >= 1) rho(t) summed
    up to the first negative rho: a series of n samples holds n / (2 tau) independent ones."""
    a = np.asarray(series, dtype=np.float64)
    a = a - a.mean()
    if not np.any(a):
        return 0.5
    corr = np.correlate(a, a, "full")[len(a) - 1:] / np.dot(a, a)
    negative = np.nonzero(corr < 0)[0]
    return 0.5 + float(np.sum(corr[1:negative[0] if len(negative) else len(corr)]))

