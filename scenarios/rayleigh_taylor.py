"""Rayleigh-Taylor growth: a heavy fluid over a light one between walls, one wavelength periodic along
the interface, against the viscous dispersion relation (Chandrasekhar 1961; the seed compares with
analytical solutions).

Fluid a (rho0, below) and fluid b (density_ratio rho0 > rho0, above) each fill ``depth``
wavelengths, each particle at its hydrostatic density (``layers``). One mode of wavelength L = n_x
dx starts with the velocity of the viscous eigenmode (warpsph.analytic.rayleigh_taylor_mode),
v_y = w0 w(y - y_i) cos(k x), w0 = n a0 with k a0 = ``ka0``. Its amplitude is the fluid's v_y Fourier mode V(t) = (2 / N) sum_i v_y,i cos(k x_i)
and the interface's displacement a(t) = a0 + int V dt; the growth rate is the slope of log V over
the frames with 2 a0 <= a <= 0.1 / k (the linear phase, past the start), against the root of the
4 x 4 interface determinant (warpsph.analytic.rayleigh_taylor_rate). With ``k_over_kc`` > 0 the
PF-SPH surface tension sigma = Delta rho g (k_over_kc / k)^2, k_c = (Delta rho g / sigma)^(1/2): at
k > k_c the mode does not grow.
"""

import math

import numpy as np

from warpsph.analytic import rayleigh_taylor_mode, rayleigh_taylor_rate
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario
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
                                nu_lower=p["nu"], nu_upper=p["nu"], g=p["gravity"], sigma=tension(p))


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
    k, n_ref = wavenumber(p), exact_rate(p)
    height = 2 * p["depth"] * p["n_x"]
    s = layers_setup({**p, "n_y": height, "sigma": tension(p), "fraction": 0.5, "kT": 0.0, "seed": 0, "theta0": 90.0,
                      "slip_length": 0.0, "t_out": (1.0,)})  # t_out: set below
    growth = n_ref if n_ref > 0 else rayleigh_taylor_rate(k, rho_lower=p["rho0"],
                                                         rho_upper=p["rho0"] * p["density_ratio"], nu_lower=p["nu"],
                                                         nu_upper=p["nu"], g=p["gravity"])
    x, fluid = s.particles["x"], s.particles["phase"] != 2
    y_i = height * p["dx"] / 2
    w0 = growth * p["ka0"] / k
    w, dw_over_k = rayleigh_taylor_mode(x[fluid, 1] - y_i, growth, k, rho_lower=p["rho0"],
                                        rho_upper=p["rho0"] * p["density_ratio"], nu_lower=p["nu"], nu_upper=p["nu"],
                                        g=p["gravity"], sigma=tension(p) if n_ref > 0 else 0.0)
    v = s.particles["v"]
    v[fluid, 1] = w0 * w * np.cos(k * x[fluid, 0])
    v[fluid, 0] = -w0 * dw_over_k * np.sin(k * x[fluid, 0])
    # e-folds of the rate that take k a from ka0 past LINEAR (of the tension-free rate where the mode does not grow)
    end = 2.5 * math.log(LINEAR / p["ka0"]) / growth
    s.t_out = tuple(end * (np.arange(p["frames"]) + 1) / p["frames"])
    return s


def rayleigh_taylor_analyse(p, frames) -> dict:
    """V(t) and a(t) at each frame, the fitted rate over the linear phase and the exact one [1/s]."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    k = wavenumber(p)
    modes = []
    for x, v, phase in zip(g["position/value"], g["velocity/value"], g["species/value"]):
        fluid = (phase == FLUID_A) | (phase == FLUID_B)
        modes.append(2 * np.mean(v[fluid, 1] * np.cos(k * x[fluid, 0])))
    modes = np.array(modes)
    amplitude = p["ka0"] / k + np.concatenate([[0.0], np.cumsum(0.5 * (modes[1:] + modes[:-1]) * np.diff(times))])
    linear = (amplitude >= 2 * p["ka0"] / k) & (amplitude <= LINEAR / k) & (modes > 0)
    rate = float(np.polyfit(times[linear], np.log(modes[linear]), 1)[0]) if linear.sum() >= 4 else math.nan
    return {"time": times, "mode": modes, "amplitude": amplitude, "fitted_frames": int(linear.sum()),
            "rate": rate, "exact_rate": exact_rate(p)}


RATE_BOUND = 0.10  # the 10% of the exact viscous root


def rayleigh_taylor_check(p, results):
    exact = results["exact_rate"]
    if exact > 0:
        return [Check(f"|n / n_exact - 1|, n the slope of log V over the {results['fitted_frames']} frames of "
                      f"{2 * p['ka0']:g} <= k a <= {LINEAR:g} (n_exact = {exact:.4g} 1/s)",
                      abs(results["rate"] / exact - 1), RATE_BOUND,
                      "the viscous dispersion relation's root (Chandrasekhar 1961)")]
    grown = float(np.max(np.abs(results["amplitude"])) * wavenumber(p))
    return [Check(f"largest k a over the run (k / k_c = {p['k_over_kc']:g}: the mode does not grow; started at "
                  f"{p['ka0']:g})", grown, 2 * p["ka0"], "the dispersion relation: no growth beyond k_c")]


PARAMS = {**{k: v for k, v in WALLS.items() if k not in ("t_out", "n_y", "sigma", "kT", "seed", "theta0", "slip_length")},
          "n_x": Param(32, "", "particles per wavelength (along x, and z in 3D)", low=8, high=4096),
          "dx": Param(0.1 / 32, "m", "particle spacing (the default: a wavelength of 0.1 m)", low=0.0, low_open=True),
          "rho0": Param(1.0, "kg/m^3", "density of the lower fluid a", low=0.0, low_open=True),
          "density_ratio": Param(3.0, "", "density of the upper fluid b / that of a (> 1)", low=1e-3, high=1e3),
          "gravity": Param(9.81, "m/s^2", "gravity along -y", low=0.0, low_open=True),
          "nu": Param(1e-3, "m^2/s", "kinematic viscosity of both fluids", low=0.0, low_open=True),
          "depth": Param(1.0, "", "depth of each layer in wavelengths", low=0.0, low_open=True),
          "ka0": Param(0.01, "", "k a0 of the starting mode", low=0.0, low_open=True),
          "k_over_kc": Param(0.0, "", "k / k_c of the PF-SPH surface tension (0: none)", low=0.0),
          "frames": Param(60, "", "frames stored to the end of the linear phase", low=8, high=100000)}
RAYLEIGH_TAYLOR = Scenario("rayleigh_taylor", "heavy fluid over light: one mode's growth against the viscous "
                           "dispersion relation", PARAMS, rayleigh_taylor_setup, rayleigh_taylor_analyse,
                           rayleigh_taylor_check)
