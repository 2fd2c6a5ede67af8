"""Capillary waves: a flat PF-SPH interface at kB T between two solid walls, periodic along it, under
gravity along its normal (the seed's "fluctuations of immiscible interfaces due to thermal
fluctuations").

Fluid a (below, rho0) and fluid b (above, density_ratio rho0) fill the gap between the walls at
y = 0 and H = n_y dx, the interface at H / 2, each particle at its hydrostatic density (as
``layers``). Gravity follows from the gravity number G = (rho_a - rho_b) g / (sigma q_min^2),
q_min = 2 pi / L the box's smallest mode: G = 0 with equal densities, G > 0 with the lighter fluid
above (stable), -1 < G < 0 with the heavier above (capillary-stabilised, its smallest modes
enhanced); G <= -1 would make the smallest mode grow and is refused.

The height of each column (one spacing wide) is fluid a's smoothed fraction integrated across a
band round the interface (warpsph.interface_modes), its modes h_q = L^-(d-1) int h(x) exp(-i q.x) dx
divided by the smoothing's transfer W(q), against equipartition: <|h_q|^2> = kB T / (L^(d-1)
(sigma q^2 + (rho_a - rho_b) g)) for q h_int < 1. The default kB T / (n_eq eps) = 0.05 is warm
enough for the PF-SPH particles to trade neighbours within the waves' correlation time: the
interface is then a liquid's, not that of the elastic lattice a colder run keeps.
"""

from dataclasses import replace
import math

import numpy as np

from warpsph.interface_modes import (autocorrelation_time, column_heights, height_modes, smoothing_transfer,
                                     wavevectors)
from warpsph.params import Param, ParameterError, output_times
from warpsph.scenario import Check, Scenario, Setup
from warpsph.scenarios.multiphase import FLUID_A, SOLID, WALLS, layers_setup

BAND = 6  # spacings beyond h_int on each side of the interface that the height's band reaches
SMOOTHING = 1.0  # width of the height's gaussian / dx


def gravity_of(p: dict) -> float:
    """g [m/s^2] of the gravity number G; refused where it would make a mode of the box grow or does
    not match the densities' order."""
    G, ratio = p["G"], p["density_ratio"]
    q_min = 2 * math.pi / (p["n_x"] * p["dx"])
    if G <= -1:
        raise ParameterError(f"parameter 'G' = {G:g} is not allowed: sigma q_min^2 + (rho_a - rho_b) g = "
                             f"sigma q_min^2 (1 + G) <= 0 makes the box's smallest mode grow; allowed: G > -1")
    if G != 0 and (ratio == 1 or G * (1 - ratio) < 0):
        raise ParameterError(f"parameter 'G' = {G:g} is not allowed with density_ratio = {ratio:g}: G = (rho_a - "
                             f"rho_b) g / (sigma q_min^2) with g > 0 takes the sign of 1 - density_ratio (0 for equal "
                             f"densities)")
    return G * p["sigma"] * q_min ** 2 / (p["rho0"] * (1 - ratio)) if G != 0 else 0.0


def band_of(p: dict) -> tuple:
    """(bottom, top) [m] of the band the heights integrate over."""
    half = (p["h_int_over_dx"] + BAND) * p["dx"]
    return p["n_y"] * p["dx"] / 2 - half, p["n_y"] * p["dx"] / 2 + half


def capillary_waves_setup(p: dict) -> Setup:
    dx, h_int = p["dx"], p["h_int_over_dx"] * p["dx"]
    if p["kT"] <= 0:
        raise ParameterError(f"parameter 'kT' = {p['kT']:g} J is not allowed: the waves are thermal; allowed: kT > 0")
    if 2 * math.pi * h_int / (p["n_x"] * dx) >= 1:
        raise ParameterError(f"parameter 'n_x' = {p['n_x']} is not allowed: the smallest mode q_min = 2 pi / L needs "
                             f"q_min h_int < 1; allowed: n_x > {2 * math.pi * p['h_int_over_dx']:.1f}")
    reach = p["h_int_over_dx"] + BAND + 3 * SMOOTHING + 2 * p["h_over_dx"]
    if p["n_y"] < 2 * reach:
        raise ParameterError(f"parameter 'n_y' = {p['n_y']} is not allowed: each layer must hold the height's band, "
                             f"its gaussian and a kernel support beyond them; allowed: n_y >= {math.ceil(2 * reach)}")
    # the frames keep what the heights need: an ensemble's frames cost more than its steps
    return replace(layers_setup({**p, "gravity": gravity_of(p), "fraction": 0.5}), frame_fields=("position", "species"))


def mode_theory(p: dict, q: np.ndarray, sigma: float) -> np.ndarray:
    """Equipartition <|h_q|^2> [m^2] = kB T / (L^(d-1) (sigma q^2 + (rho_a - rho_b) g)) at wavenumbers q."""
    delta_rho_g = p["rho0"] * (1 - p["density_ratio"]) * gravity_of(p)
    return p["kT"] / ((p["n_x"] * p["dx"]) ** (p["dim"] - 1) * (sigma * q ** 2 + delta_rho_g))


def capillary_waves_analyse(p, frames, sigma: float | None = None) -> dict:
    """R_q(t) = |h_q|^2 / W(q)^2 over equipartition's <|h_q|^2> (``sigma``, default the prescribed
    one) at each frame after the first, averaged over the modes of each shell of |q| (one q_min
    wide) with q h_int < 1; per shell its mean, integrated autocorrelation time [frames] and the
    mean's standard error under equipartition, where each mode's |h_q|^2 is exponential (relative
    variance 1): (modes x independent samples)^(-1/2). One run holds a few correlation times, too
    few for an error from the scatter (the study takes that over its members)."""
    g = frames["particles/all"]
    dim, dx, n = p["dim"], p["dx"], p["n_x"]
    indices, q = wavevectors(n, dim, dx)
    norm = np.linalg.norm(q, axis=1)
    used = norm * p["h_int_over_dx"] * dx < 1
    indices, q, norm = tuple(i[used] for i in indices), q[used], norm[used]
    q_min = 2 * math.pi / (n * dx)
    shell = np.rint(norm / q_min).astype(int)
    shells = np.unique(shell)
    sigma = p["sigma"] if sigma is None else sigma
    scale = mode_theory(p, norm, sigma) * smoothing_transfer(q, SMOOTHING * dx, dim) ** 2
    later = np.nonzero(g["position/time"][:] > g["position/time"][0])[0]
    series = []
    for k in later:
        heights = column_heights(g["position/value"][k], g["species/value"][k], FLUID_A, SOLID, dx, n,
                                 n if dim == 3 else 1, band_of(p), SMOOTHING * dx)
        r = np.abs(height_modes(heights, indices)) ** 2 / scale
        series.append([r[shell == s].mean() for s in shells])
    series = np.array(series)
    tau = np.array([autocorrelation_time(series[:, j]) for j in range(len(shells))])
    modes = np.array([np.sum(shell == s) for s in shells])
    samples = len(later) / (2 * tau)
    return {"q": shells * q_min, "modes_per_shell": modes, "ratio_series": series, "ratio": series.mean(axis=0),
            "ratio_error": 1 / np.sqrt(samples * modes), "correlation_frames": tau,
            "mean_ratio": float(series.mean()), "mean_ratio_error": float(1 / np.sqrt(np.sum(samples * modes))),
            "independent_samples": float(samples[0])}


MEAN_BOUND = 0.05  # the modes' mean R_q within 5% (issue 44), plus 3 standard errors of that mean
MODE_BOUND = 3.0  # each mode's R_q within 3 standard errors of 1


def capillary_waves_check(p, results):
    ratio, error = np.asarray(results["ratio"]), np.asarray(results["ratio_error"])
    q = ", ".join(f"{x:.3g}" for x in results["q"])
    mean_error = results["mean_ratio_error"]
    theory = "equipartition of the interface's modes at the prescribed sigma (capillary-wave theory)"
    return [Check(f"largest |R_q - 1| / its standard error under equipartition, R_q = <|h_q|^2> L^(d-1) "
                  f"(sigma q^2 + Delta rho g) / kB T over the modes with q h_int < 1 (q = {q} 1/m; "
                  f"{results['independent_samples']:.0f} independent samples of the smallest)",
                  float(np.max(np.abs(ratio - 1) / error)), MODE_BOUND, theory),
            Check(f"|mean R_q - 1| (bound: 5% + 3 standard errors of {mean_error:.3g})",
                  abs(results["mean_ratio"] - 1), MEAN_BOUND + 3 * mean_error, theory)]


PARAMS = {**WALLS,
          "n_x": Param(32, "", "particles along the interface (x, and z in 3D; the default has one mode with "
                       "q h_int < 1: the CPU's test)", low=4, high=4096),
          "n_y": Param(34, "", "fluid particles between the walls", low=8, high=4096),
          "density_ratio": Param(1.0, "", "density of fluid b (above) / density of fluid a (below)", low=1e-3,
                                 high=1e3),
          "G": Param(0.0, "", "gravity number (rho_a - rho_b) g / (sigma q_min^2), q_min = 2 pi / L", low=-1.0,
                     low_open=True),
          "nu": Param(2.5e-7, "m^2/s", "kinematic viscosity (the default damps the smallest mode of the default box "
                      "about critically, 2 nu q^2 ~ (sigma q^3 / (rho_a + rho_b))^(1/2): the shortest correlation "
                      "time)", low=0.0, low_open=True),
          "kT": Param(6.13e-12, "J", "thermal energy (the default: kB T / (n_eq eps) = 0.05 at the default sigma, "
                      "dx and shape in 2D: a thermal speed of 0.32 the capillary speed)", low=0.0),
          "seed": Param(1, "", "seed of the random stress", low=0),
          "t_out": output_times(tuple(round(0.02 + k * 1e-3, 7) for k in range(31)))}
CAPILLARY_WAVES = Scenario("capillary_waves", "a flat interface at kB T between walls: its modes against "
                           "capillary-wave theory", PARAMS, capillary_waves_setup, capillary_waves_analyse,
                           capillary_waves_check)
