"""Fluctuating hydrodynamics in a periodic box at rest (seed slides 3-6).

``thermal_box``: random stresses at temperature kB T heat a fluid at rest to equipartition,
m <v_a^2> = kB T; transverse velocity modes then relax as exp(-nu k^2 t). The default (16 x 16,
2000 steps, 3 s on one CPU core) checks equipartition; a run of 1000 decay times of the slowest
mode checks nu too (the validated one, 17 s: ``--set n_side=12 --set t_end=4e-3 --set
frames=6600 --set t_equilibrate=0.02``).
``concentration_box``: a uniform solute mass fraction C0 with the random diffusion flux; its
static structure factor is flat, S_cc(k) = C0 (1 - C0) / N_m with N_m = m / m0 solute
molecules per particle, and the solute mass is conserved exactly (the default: 16000 steps at
half the diffusive limit, 14 s on one CPU core).
"""

import numpy as np

from warpsph.measure import (fit_decay_rate, kinetic_temperature, normality_ks, structure_factor,
                             time_correlation, transverse_velocity_modes, wavevectors)
from warpsph.params import Param
from warpsph.scenario import Check, Scenario
from warpsph.scenarios.box import BOX, periodic_box
from warpsph.terms.diffusion import Diffusion
from warpsph.terms.random_flux import RandomFlux
from warpsph.terms.random_stress import RandomStress

STATISTICS = {
    "seed": Param(1, "", "run seed (Philox key of every random number)", low=0),
    "t_end": Param(2.5e-4, "s", "simulated time", low=0.0, low_open=True),
    "frames": Param(250, "", "frames stored, evenly spaced in time", low=1, high=100000),
    "t_equilibrate": Param(0.2, "", "fraction of the run left out of the statistics", low=0.0, high=0.9),
}

THERMAL = {**BOX, **STATISTICS,
           "dx": Param(1e-6, "m", "particle spacing", low=0.0, low_open=True),
           "kT": Param(4.11e-21, "J", "thermal energy kB T", low=0.0)}

CONCENTRATION = {**BOX, **STATISTICS,
                 "t_end": Param(1e-3, "s", "simulated time", low=0.0, low_open=True),
                 "frames": Param(1000, "", "frames stored, evenly spaced in time", low=1, high=100000),
                 "dt_over_limit": Param(0.5, "", "time step / its smallest stability limit, where dt = 0 (explicit "
                                        "Euler inflates S_cc(k) by 1 / (1 - D k^2 dt / 2): at the largest k +4.5% "
                                        "at one half, +9% at the limit)", low=0.0, low_open=True, high=1.0),
                 "dx": Param(1e-6, "m", "particle spacing", low=0.0, low_open=True),
                 "kT": Param(0.0, "J", "thermal energy kB T (random stress)", low=0.0),
                 "c0": Param(0.3, "", "initial uniform solute mass fraction", low=0.0, high=1.0),
                 "diffusivity": Param(1e-6, "m^2/s", "solute diffusion coefficient D", low=0.0, low_open=True),
                 "molecules_per_particle": Param(1000.0, "", "N_m = m / m0, m0 the solute molecular mass",
                                                 low=0.0, low_open=True)}


def particle_mass(p) -> float:
    return p["rho0"] * p["dx"] ** p["dim"]


def output_times(p):
    return np.linspace(0.0, p["t_end"], p["frames"] + 1)[1:]


def random_stress(p) -> list:
    """The random stress at the scenario's kT (none at kT = 0)."""
    return [RandomStress(kT=p["kT"])] if p["kT"] > 0 else []


def thermal_setup(p):
    v_th = np.sqrt(p["kT"] / particle_mass(p))
    return periodic_box(p, v_max=max(4 * v_th, 1e-30), t_out=output_times(p), terms=random_stress(p), seed=p["seed"])


def concentration_setup(p):
    v_th = np.sqrt(p["kT"] / particle_mass(p))
    # at rest without kB T the sound speed only sets dt: 1e-3 D/dx keeps the diffusive limit in charge
    terms = [*random_stress(p), Diffusion(diffusivity=p["diffusivity"]),
             RandomFlux(solute_mass=particle_mass(p) / p["molecules_per_particle"])]
    s = periodic_box(p, v_max=4 * v_th if p["kT"] > 0 else 1e-3 * p["diffusivity"] / p["dx"], t_out=output_times(p),
                     terms=terms, seed=p["seed"])
    s.particles["conc"] = np.full(len(s.particles["x"]), p["c0"])
    s.dt = p["dt"] or p["dt_over_limit"] * min(s.model.dt_limits().values())
    return s


def equilibrium_frames(p, frames):
    g = frames["particles/all"]
    t = g["velocity/time"][:]
    keep = t > p["t_equilibrate"] * p["t_end"]
    return g, t, keep


def thermal_analyse(p, frames) -> dict:
    """Kinetic temperature / kT per component, KS normality p-value, and nu fitted to the decay of
    the transverse velocity modes at the two smallest |k|."""
    g, t, keep = equilibrium_frames(p, frames)
    dim = p["dim"]
    v = g["velocity/value"][keep]
    mass = g["mass"][:]
    temperature = kinetic_temperature(mass, v, dim)
    _, p_value = normality_ks((v - v.mean(axis=1, keepdims=True)) / np.sqrt(p["kT"] / mass[None, :, None]))
    side = p["n_side"] * p["dx"]
    k1 = 2 * np.pi / side
    x = g["position/value"][keep]
    dt_frame = t[1] - t[0]
    nu_fit = []
    for shell in (1.0, np.sqrt(2.0)):  # |k| = k1 and sqrt(2) k1 (in 2D and 3D, in the xy plane)
        ks = wavevectors((side, side, side), dim, 1)
        ks = ks[np.isclose(np.linalg.norm(ks, axis=1), shell * k1) & np.isclose(ks[:, 2], 0.0)]
        modes = transverse_velocity_modes(x, v, ks)
        tau = 1.0 / (p["nu"] * (shell * k1) ** 2)
        lags = int(min(len(modes) // 4, max(2, round(tau / dt_frame))))
        corr = time_correlation(modes, lags)
        try:
            nu_fit.append(fit_decay_rate(np.arange(lags + 1) * dt_frame, corr) / (shell * k1) ** 2)
        except ValueError:  # too few frames per decay time to fit: no estimate
            nu_fit.append(np.nan)
    return {"temperature_over_kT": temperature / p["kT"], "ks_p_value": p_value, "nu_fit": np.array(nu_fit),
            "frames_used": int(keep.sum())}


def concentration_analyse(p, frames) -> dict:
    """S_cc(k) over the smallest wavevectors / its prediction C0 (1 - C0) / N_m, and the drift of sum m C."""
    g, t, keep = equilibrium_frames(p, frames)
    side = p["n_side"] * p["dx"]
    ks = wavevectors((side, side, side), p["dim"], 3)
    c = g["concentration/value"][:]
    s = structure_factor(g["position/value"][keep], c[keep], ks)
    predicted = p["c0"] * (1 - p["c0"]) / p["molecules_per_particle"]
    mass = g["mass"][:].astype(np.float64)
    solute = c.astype(np.float64) @ mass
    return {"k": np.linalg.norm(ks, axis=1), "s_cc": s, "s_cc_over_prediction": s / predicted,
            "solute_mass_drift": float(np.max(np.abs(solute - solute[0])) / solute[0])}


TEMPERATURE_BOUND = 0.03  # docs/fluctuations.md: equipartition, each component within 3%
NU_BOUND = 0.10  # docs/fluctuations.md: nu fitted to the transverse modes' decay, within 10%
MODE_DECAY_TIMES = 1000  # decay times 1 / (nu k1^2) in the statistics for a fit of nu within ~3% (tests)
S_CC_BOUND = 0.10  # docs/fluctuations.md: S_cc / its prediction in each half of k, within 10%
SOLUTE_DRIFT_BOUND = 1e-6  # docs/fluctuations.md: float32 rounding of sum m C


def thermal_check(p, results):
    """Equipartition; nu where the statistics hold MODE_DECAY_TIMES of the slowest mode, k1 = 2 pi / side."""
    checks = [Check("largest |m <v_a^2> / kB T - 1| of the components", float(np.max(np.abs(
        results["temperature_over_kT"] - 1))), TEMPERATURE_BOUND, "equipartition, m <v_a^2> = kB T")]
    k1 = 2 * np.pi / (p["n_side"] * p["dx"])
    if (1 - p["t_equilibrate"]) * p["t_end"] * p["nu"] * k1 ** 2 >= MODE_DECAY_TIMES:
        checks.append(Check("largest |nu fitted / nu - 1| at |k| = k1, sqrt(2) k1",
                            float(np.max(np.abs(results["nu_fit"] / p["nu"] - 1))), NU_BOUND,
                            "the transverse modes' decay exp(-nu k^2 t)"))
    return checks


def concentration_check(p, results):
    """S_cc flat at its prediction in each half of the wavevectors; the solute mass conserved."""
    ratio, k = results["s_cc_over_prediction"], results["k"]
    low = k <= np.median(k)
    flat = "the flat S_cc(k) = C0 (1 - C0) / N_m"
    return [Check("|mean S_cc / prediction - 1| over the lower half of k", float(abs(ratio[low].mean() - 1)),
                  S_CC_BOUND, flat),
            Check("|mean S_cc / prediction - 1| over the upper half of k", float(abs(ratio[~low].mean() - 1)),
                  S_CC_BOUND, flat),
            Check("largest |sum m C - its initial value| / the initial value", results["solute_mass_drift"],
                  SOLUTE_DRIFT_BOUND, "exact solute conservation (antisymmetric fluxes)")]


THERMAL_BOX = Scenario("thermal_box", "periodic fluid at rest heated by random stresses to kB T", THERMAL,
                       thermal_setup, thermal_analyse, thermal_check)
CONCENTRATION_BOX = Scenario("concentration_box", "uniform solute with the random diffusion flux",
                             CONCENTRATION, concentration_setup, concentration_analyse, concentration_check)
