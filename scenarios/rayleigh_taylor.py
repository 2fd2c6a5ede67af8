"""Rayleigh-Taylor growth: a heavy fluid over a light one between walls, one wavelength periodic along
the interface, against the viscous dispersion relation (Chandrasekhar 1961; the seed compares with
analytical solutions).

Fluid a (rho0, below) and fluid b (density_ratio rho0 > rho0, above) each fill ``depth``
wavelengths, each particle at its hydrostatic density (``layers``). One mode of wavelength L = n_x
dx starts as the viscous eigenmode (warpsph.analytic.rayleigh_taylor_mode) of interface amplitude
a0, k a0 = ``ka0``: every particle displaced by xi = a0 (-(Dw / k) sin(k x), w cos(k x)) and moving
at n xi (a mode that does not grow: displaced by the tension-free eigenmode, at rest). The interface's amplitude a(t) is a0 plus the fluid's displacement since the start projected
on the eigenmode's shape s_i = xi_i / a0 (a0 + sum d_i . s_i / sum |s_i|^2); the growth rate is the slope of
log a over the frames with 2 a0 <= a <= 0.1 / k (the linear phase), against the root of the
4 x 4 interface determinant (warpsph.analytic.rayleigh_taylor_rate). With ``k_over_kc`` > 0 the
PF-SPH surface tension sigma = Delta rho g (k_over_kc / k)^2, k_c = (Delta rho g / sigma)^(1/2): at
k > k_c the mode does not grow (an oscillation that viscosity damps stays below a0; the check allows
NO_GROWTH a0).

The viscous form is the central one, whose stress is the symmetric mu (grad v + grad v^T): across the
interface, where mu jumps threefold at equal nu, it keeps mu (du/dy + dv/dx) continuous, Morris's form
mu du/dy only. The smoothing length is 2 dx (the multiphase scenes' 1.5 dx elsewhere). At nu = 1e-2,
lambda = 0.1, 32 per wavelength the mode grew 25% too fast with Morris's form at h = 1.5 dx (24% at
64 per wavelength: an error of the quadrature, O(Delta / h), not of the resolution; 16% more with 3
Pa more background pressure), 13% with Morris's form at 2 dx and 3% with the central form at 2 dx.
"""

import dataclasses
import math

import numpy as np

from warpsph.analytic import rayleigh_taylor_mode, rayleigh_taylor_rate
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario
from warpsph.terms.common import COMMON
from warpsph.scenarios.multiphase import FLUID_A, FLUID_B, WALLS, layers_setup

LINEAR = 0.1  # k a at the end of the linear phase the fit takes


def wavenumber(p: dict) -> float:
    return 2 * math.pi / (p["n_x"] * p["dx"])


def tension(p: dict) -> float:
    """sigma [N/m (3D), N (2D)] of k / k_c."""
    return p["rho0"] * (p["density_ratio"] - 1) * p["gravity"] * (p["k_over_kc"] / wavenumber(p)) ** 2


def exact_rate(p: dict) -> float:
    """The growth rate [1/s] of the viscous interface determinant."""
    return rayleigh_taylor_rate(wavenumber(p), rho_lower=p["rho0"], rho_upper=p["rho0"] * p["density_ratio"],
                                nu_lower=p["nu"], nu_upper=p["viscosity_ratio"] * p["nu"], g=p["gravity"],
                                sigma=tension(p))


def seed_rate(p: dict) -> float:
    """The exact rate [1/s], or without the tension where the mode does not grow: that of the seed."""
    n = exact_rate(p)
    return n if n > 0 else exact_rate({**p, "k_over_kc": 0.0})


def mode_displacement(p: dict, x: np.ndarray) -> np.ndarray:
    """xi / a0 (x, y) at positions x [m] (N x 2) of the seed's eigenmode, a = a0 at the interface."""
    k, n = wavenumber(p), seed_rate(p)
    w, dw_over_k = rayleigh_taylor_mode(x[:, 1] - p["depth"] * p["n_x"] * p["dx"], n, k, rho_lower=p["rho0"],
                                        rho_upper=p["rho0"] * p["density_ratio"], nu_lower=p["nu"],
                                        nu_upper=p["viscosity_ratio"] * p["nu"], g=p["gravity"],
                                        sigma=tension(p) if exact_rate(p) > 0 else 0.0)
    return np.stack([-dw_over_k * np.sin(k * x[:, 0]), w * np.cos(k * x[:, 0])], axis=1)


def rayleigh_taylor_setup(p: dict):
    if not p["density_ratio"] > 1:
        raise ParameterError(f"parameter 'density_ratio' = {p['density_ratio']:g} is not allowed: the upper fluid "
                             "must be the heavier; allowed: density_ratio > 1")
    if p["ka0"] > LINEAR:
        raise ParameterError(f"parameter 'ka0' = {p['ka0']:g} is not allowed: the start must be in the linear phase; "
                             f"allowed: ka0 <= {LINEAR:g} (a0 at most a tenth of the wavelength / 2 pi)")
    if p["depth"] < 1:
        raise ParameterError(f"parameter 'depth' = {p['depth']:g} is not allowed: each layer at least a wavelength "
                             "deep (the walls then slow the mode by less than exp(-2 pi)); allowed: depth >= 1")
    height = 2 * p["depth"] * p["n_x"]
    s = layers_setup({**p, "n_y": height, "sigma": tension(p), "fraction": 0.5, "kT": 0.0, "seed": 0, "theta0": 90.0,
                      "slip_length": 0.0, "t_out": (1.0,)})  # t_out: set below
    x, fluid = s.particles["x"], s.particles["phase"] != 2
    xi = p["ka0"] / wavenumber(p) * mode_displacement(p, x[fluid, :2])
    x[fluid, :2] += xi
    if exact_rate(p) > 0:  # a growing mode starts on its eigenmode; a stable one from rest
        s.particles["v"][fluid, :2] = exact_rate(p) * xi
    # e-folds of the rate that take k a from ka0 to ka_end (of the tension-free rate where the mode does not grow)
    end = math.log(p["ka_end"] / p["ka0"]) / seed_rate(p)
    s.t_out = tuple(end * (np.arange(p["frames"]) + 1) / p["frames"])
    return s


def rayleigh_taylor_analyse(p, frames) -> dict:
    """The interface's amplitude a(t) [m], the fluid's displacement projected on the eigenmode, at each
    frame; the rate [1/s] fitted to log a over the linear phase, and the exact one."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    k, side = wavenumber(p), p["n_x"] * p["dx"]
    phase = g["species/value"][0]
    fluid = (phase == FLUID_A) | (phase == FLUID_B)
    x0 = g["position/value"][0][fluid, :2].astype(np.float64)
    shape = mode_displacement(p, x0)  # xi / a0 at each fluid particle
    norm = np.sum(shape * shape)
    amplitude = []
    for x in g["position/value"]:
        d = x[fluid, :2] - x0
        d[:, 0] -= side * np.round(d[:, 0] / side)  # the periodic x: the nearest image
        amplitude.append(p["ka0"] / k + np.sum(d * shape) / norm)
    amplitude = np.array(amplitude)
    linear = (amplitude >= 2 * p["ka0"] / k) & (amplitude <= LINEAR / k)
    linear &= np.cumsum(~linear & (amplitude > LINEAR / k)) == 0  # up to the first frame beyond
    rate = float(np.polyfit(times[linear], np.log(amplitude[linear]), 1)[0]) if linear.sum() >= 4 else math.nan
    return {"time": times, "amplitude": amplitude, "fitted_frames": int(linear.sum()), "rate": rate,
            "exact_rate": exact_rate(p)}


RATE_BOUND = 0.10  # the 10% of the exact viscous root
NO_GROWTH = 1.5  # k a / k a0 of a mode beyond k_c: at most 1 (a damped oscillation), half again for the lattice's
# rearrangement at the interface, whose displacements (~0.05 dx) are the start's a0 at 32 per wavelength


def rayleigh_taylor_check(p, results):
    exact = results["exact_rate"]
    if exact > 0:
        return [Check(f"|n / n_exact - 1|, n the slope of log a over the {results['fitted_frames']} frames of "
                      f"{2 * p['ka0']:g} <= k a <= {LINEAR:g} (n_exact = {exact:.4g} 1/s)",
                      abs(results["rate"] / exact - 1), RATE_BOUND,
                      "the viscous dispersion relation's root (Chandrasekhar 1961)")]
    grown = float(np.max(np.abs(results["amplitude"])) * wavenumber(p))
    return [Check(f"largest k a over the run (k / k_c = {p['k_over_kc']:g}: the mode does not grow; started at "
                  f"{p['ka0']:g})", grown, NO_GROWTH * p["ka0"], "the dispersion relation: no growth beyond k_c")]


PARAMS = {**{k: v for k, v in WALLS.items()
             if k not in ("t_out", "n_y", "sigma", "kT", "seed", "theta0", "slip_length")},
          "viscous_form": dataclasses.replace(COMMON["viscous_form"], default="central"),
          "h_over_dx": Param(2.0, "", "smoothing length / particle spacing (2: see the module's docstring)", low=0.8,
                             high=3.0),
          "n_x": Param(32, "", "particles per wavelength (along x, and z in 3D)", low=8, high=4096),
          "dx": Param(0.1 / 32, "m", "particle spacing (the default: a wavelength of 0.1 m)", low=0.0, low_open=True),
          "rho0": Param(1.0, "kg/m^3", "density of the lower fluid a", low=0.0, low_open=True),
          "density_ratio": Param(3.0, "", "density of the upper fluid b / that of a (> 1)", low=1e-3, high=1e3),
          "gravity": Param(9.81, "m/s^2", "gravity along -y", low=0.0, low_open=True),
          "nu": Param(1e-3, "m^2/s", "kinematic viscosity of fluid a (below; b: viscosity_ratio times it)", low=0.0,
                      low_open=True),
          "depth": Param(1.0, "", "depth of each layer in wavelengths", low=0.0, low_open=True),
          "ka0": Param(0.01, "", "k a0 of the starting mode", low=0.0, low_open=True),
          "k_over_kc": Param(0.0, "", "k / k_c of the PF-SPH surface tension (0: none)", low=0.0),
          "ka_end": Param(0.15, "", "k a at the end of the run, in e-folds of the exact rate (the linear phase "
                          f"ends at {LINEAR:g})", low=LINEAR),
          "frames": Param(30, "", "frames stored", low=8, high=100000)}
RAYLEIGH_TAYLOR = Scenario("rayleigh_taylor", "heavy fluid over light: one mode's growth against the viscous "
                           "dispersion relation", PARAMS, rayleigh_taylor_setup, rayleigh_taylor_analyse,
                           rayleigh_taylor_check)
