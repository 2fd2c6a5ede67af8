"""Giant fluctuations of a miscible front (the seed's last validation: Vailati et al. 2011; Kordilla,
Pan and Tartakovsky 2014): the whole stochastic model at once.

``giant_fluctuations``: a solution between no-slip walls held at C_bottom and C_top (2D, periodic
along x, L_x = ``aspect`` L), started from the linear profile, with the random stress at kB T, the
random flux (``molecules_per_particle``) and, at ``lambda_l`` > 0, gravity along -y with the
denser fluid below (Buoyancy, its linear background held out with its hydrostatic pressure;
beta Delta C = 0.01, g from Lambda L). The measurement: the gap-averaged concentration's modes
c_bar_q = (L_x L)^-1 sum_i V_i (C_i - C0(y_i)) exp(-i q x_i), q = 2 pi m / L_x, and S(q) = L_x L <|c_bar_q|^2>
over the frames after ``equilibrate``; less the equilibrium part S_eq = L^-1 integral m0 C0 (1 -
C0) / rho dy, the nonequilibrium S_NE against the confined theory of the same walls
(warpsph.giant_fluctuations, computed, not fitted) and the bulk's S_inf / (q^4 + Lambda^4).
The default is a CPU stand-in (16 across, one run of 8 gap times): its check is the spectrum's
mean over q L = 1.6 ... 9.4 against the confined theory within 3 of its wide standard errors; the
study giant-fluctuations runs the issue's sizes as batched ensembles on a GPU.
"""

import dataclasses
import functools
import math

import numpy as np

from warpsph.giant_fluctuations import bulk_spectrum, confined_spectrum, rolloff, s_inf
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario
from warpsph.scenarios.channel import FLUID, WALL, channel_setup
from warpsph.scenarios.solute import SOLUTE, add_solute
from warpsph.terms.buoyancy import Buoyancy
from warpsph.terms.random_flux import RandomFlux
from warpsph.terms.random_stress import RandomStress
from warpsph.terms.solute_walls import SoluteWalls

EXPANSION = 0.01  # beta Delta C: the Boussinesq density contrast across the gap

PARAMS = {**{k: v for k, v in SOLUTE.items() if k != "nu"},
          "n_across": Param(16, "", "fluid particles across the gap", low=8, high=4096),
          "width": Param(1.6e-5, "m", "the gap L", low=0.0, low_open=True),
          "aspect": Param(4.0, "", "L_x / L, the periodic length over the gap", low=1.0, high=64.0),
          # D held and nu = Sc D: the time step is the sound's at Sc <= 10 and the slowest mode's time L^2 / (pi^2 D)
          "diffusivity": Param(1e-6 / 3, "m^2/s", "solute diffusion coefficient D", low=0.0, low_open=True),
          "schmidt": Param(3.0, "", "Sc = nu / D, the kinematic viscosity's ratio to D", low=0.1, high=1e3),
          # the fluctuations of C must stand well above float32's rounding of C (about 1e-8): the equilibrium
          # variance C (1 - C) / N_m = 1e-6 a particle, and kB T such that S_NE / S_eq = 18 at q L = 19
          "kT": Param(4e-11, "J", "thermal energy kB T (2D: per unit depth)", low=0.0, low_open=True),
          "molecules_per_particle": Param(2e5, "", "N_m = m / m0, m0 the solute molecular mass", low=0.0,
                                          low_open=True),
          "mach": dataclasses.replace(SOLUTE["mach"], default=0.3),
          "lambda_l": Param(0.0, "", "Lambda L, gravity's roll-off times the gap (0: no gravity)", low=0.0),
          # 6 of 64 along: wavelengths down to 10.7 dx, where the operators' discretisation adds less than the
          # default run's statistical error (the study: +13% at q dx = 0.6, 32 across)
          "modes": Param(6, "", "modes q = 2 pi m / L_x, m = 1 ... modes, in the spectrum", low=1, high=1000),
          "seed": Param(1, "", "run seed (Philox key of every random number)", low=0),
          "dt_over_limit": Param(1.0, "", "time step / its smallest stability limit", low=0.0, low_open=True,
                                 high=1.0),
          "gap_times": Param(8.0, "", "the run's length in gap times L^2 / (pi^2 D), the slowest mode's about",
                             low=0.0, low_open=True),
          "frames": Param(400, "", "frames stored, evenly spaced in time", low=20, high=1000000),
          "equilibrate": Param(0.25, "", "fraction of the frames left out of the statistics", low=0.0, high=0.9)}


def fluid_properties(p) -> dict:
    """nu, D [m^2/s], G [1/m], g beta [m/s^2], m0 [kg], S_inf [1/m^2] and Lambda [1/m] of the scene."""
    L = p["width"]
    diffusivity = p["diffusivity"]
    nu = p["schmidt"] * diffusivity
    gradient = (p["c_top"] - p["c_bottom"]) / L
    g_beta = (p["lambda_l"] / L) ** 4 * nu * diffusivity / abs(gradient) if p["lambda_l"] > 0 else 0.0
    mass = p["rho0"] * (L / p["n_across"]) ** 2
    return {"nu": nu, "diffusivity": diffusivity, "gradient": gradient, "g_beta": g_beta,
            "solute_mass": mass / p["molecules_per_particle"],
            "s_inf": s_inf(p["kT"], gradient, p["rho0"], nu, diffusivity),
            "rolloff": rolloff(1.0, g_beta, gradient, nu, diffusivity)}


def giant_fluctuations_setup(p):
    if p["dim"] != 2:
        raise ParameterError(f"parameter 'dim' = {p['dim']}: the giant-fluctuation scene is 2D; allowed: 2")
    f = fluid_properties(p)
    dx = p["width"] / p["n_across"]
    v_th = math.sqrt(p["kT"] / (p["rho0"] * dx ** 2))
    s = channel_setup({**p, "nu": f["nu"], "slip_length": 0.0, "viscosity_ratio": 1.0, "t_out": (1.0,),
                       "n_along": round(p["aspect"] * p["n_across"])}, v_max=6 * v_th, force=0.0, wall_speed=0.0)
    # 6 thermal speeds: a batched ensemble of 1e5 particles over 1e4 steps meets 4 (exp(-8) a draw) and
    # breaks the lists' schedule; exp(-18) it does not
    terms = [RandomStress(kT=p["kT"]), RandomFlux(solute_mass=f["solute_mass"]),
             SoluteWalls(held=(("bottom", p["c_bottom"]), ("top", p["c_top"])))]
    if f["g_beta"] > 0:
        beta = EXPANSION / abs(p["c_bottom"] - p["c_top"])
        terms.append(Buoyancy(g=(0.0, -f["g_beta"] / beta, 0.0), beta=beta if p["c_bottom"] > p["c_top"] else -beta,
                              c_ref=p["c_bottom"], c_ref_gradient=(0.0, f["gradient"], 0.0)))
    add_solute(s, p, terms)
    y = s.particles["x"][:, 1]
    profile = p["c_bottom"] + f["gradient"] * np.clip(y, 0.0, p["width"])
    s.particles["conc"] = np.where(s.particles["phase"] == WALL, np.where(y < 0, p["c_bottom"], p["c_top"]), profile)
    gap_time = p["width"] ** 2 / (math.pi ** 2 * p["diffusivity"])
    s.t_out = tuple(np.arange(1, p["frames"] + 1) * p["gap_times"] * gap_time / p["frames"])
    s.frame_fields = ("position", "concentration", "species")  # what the spectrum and the movie read
    return s


@functools.lru_cache(maxsize=16)
def confined_theory(q: tuple, width, kT, gradient, rho, nu, diffusivity, g_beta):
    """confined_spectrum and its correlation times once for every member of an ensemble."""
    return confined_spectrum(np.array(q), width=width, kT=kT, gradient=gradient, rho=rho, nu=nu,
                             diffusivity=diffusivity, g_beta=g_beta, correlation=True)


def giant_fluctuations_analyse(p, frames) -> dict:
    """S(q) = L_x L <|c_bar_q|^2> with its standard error over the frames after ``equilibrate``;
    S_eq; S_NE = S - S_eq against the confined theory (``theory``) and the bulk (``bulk``); S_NE /
    S_eq (how far the nonequilibrium part dominates)."""
    f = fluid_properties(p)
    g = frames["particles/all"]
    count = len(g["position/time"])
    keep = np.arange(count) >= p["equilibrate"] * count
    fluid = g["species/value"][0] == FLUID
    L = p["width"]
    length = round(p["aspect"] * p["n_across"]) * L / p["n_across"]
    volume = (L / p["n_across"]) ** 2
    q = 2 * math.pi * np.arange(1, p["modes"] + 1) / length
    x = g["position/value"][keep][:, fluid, :2].astype(np.float64)
    # C less the linear profile at the particle's height: the number density's own fluctuations (the
    # fluid's compressibility at kB T, kB T / (m c^2) a particle) would otherwise enter as C0 delta n
    c = g["concentration/value"][keep][:, fluid].astype(np.float64) - (p["c_bottom"] + f["gradient"] * x[..., 1])
    modes = np.stack([np.sum(c * np.exp(-1j * qk * x[..., 0]), axis=1) for qk in q], axis=1) * volume / (length * L)
    series = length * L * np.abs(modes) ** 2
    theory, tau_2 = confined_theory(tuple(q), L, p["kT"], f["gradient"], p["rho0"], f["nu"], f["diffusivity"],
                                    f["g_beta"])
    spectrum = series.mean(axis=0)
    # |c_bar_q|^2 of a Gaussian mode: its standard deviation its mean, correlated over the theory's tau_2
    # (frames farther apart than that: each one independent)
    times = g["position/time"][keep]
    error = spectrum * np.sqrt(np.maximum(2 * tau_2 / (times[-1] - times[0]), 1 / keep.sum()))
    y = np.linspace(0.0, L, 401)
    profile = p["c_bottom"] + f["gradient"] * y
    s_eq = float(np.mean(f["solute_mass"] * profile * (1 - profile) / p["rho0"]))
    s_ne = spectrum - s_eq
    return {"qL": q * L, "s": spectrum, "s_error": error, "s_eq": s_eq, "s_ne": s_ne, "theory": theory,
            "bulk": bulk_spectrum(q, f["s_inf"], f["rolloff"]), "s_inf": f["s_inf"], "rolloff_l": f["rolloff"] * L,
            "ne_over_eq": theory / s_eq, "ratio": s_ne / theory, "ratio_error": error / theory,
            "frames_used": int(keep.sum())}


SPECTRUM_SE = 3.0  # the modes' mean S_NE / S_confined within 3 of its standard errors


def giant_fluctuations_check(p, results):
    ratio, error = results["ratio"], results["ratio_error"]
    mean, se = float(np.mean(ratio)), float(np.sqrt(np.sum(error ** 2)) / len(ratio))
    return [Check(f"|mean S_NE / S_confined - 1| / its standard error ({se:.2g}) over q L = {results['qL'][0]:.3g} ... "
                  f"{results['qL'][-1]:.3g} (S_NE / S_eq = {results['ne_over_eq'][-1]:.3g} ... "
                  f"{results['ne_over_eq'][0]:.3g})", abs(mean - 1) / se, SPECTRUM_SE,
                  "the nonequilibrium spectrum of the linearised equations between the same walls")]


GIANT_FLUCTUATIONS = Scenario("giant_fluctuations", "nonequilibrium concentration fluctuations of a solution held "
                              "in a gradient between walls", PARAMS, giant_fluctuations_setup,
                              giant_fluctuations_analyse, giant_fluctuations_check)
