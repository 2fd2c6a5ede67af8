"""A solute between walls: the seed's advection-diffusion equation with concentrations held at solid
bodies (warpsph.terms.solute_walls) and, with gravity, its buoyancy (warpsph.terms.buoyancy).

x runs along the walls (periodic), y across them: the solids y < 0 (``bottom``) and y > L
(``top``), as in warpsph.scenarios.channel; z periodic in 3D.

``solute_channel``: the fluid at rest, the solute started from its steady profile plus the slowest
mode at ``amplitude``. ``walls``: dirichlet (C_bottom and C_top held: the linear profile, the mode
sin(pi y / L)), neumann (no flux at either wall: the uniform mean, cos(pi y / L)) or mixed (C_bottom
held, no flux at the top: uniform C_bottom, sin(pi y / (2 L))); the mode decays as exp(-lambda t),
lambda = D pi^2 / L^2 (mixed: / 4). The results: the relative L2 error of C against that exact
solution at each output (over the profile's own variation), the decay rate fitted to the mode's
projection, and the drift of the solute mass sum m C. The checks: the rate within 2%; with
dirichlet walls the profile at the last output (the run ends ``decay_times`` decay times in, the
transient down to e^-decay_times) within 0.5%; the mass within 1e-6.

``solute_wall_noise``: the fluid at rest between walls held at the same C_w, the random flux on:
the solute's equilibrium variance m0 C_w (1 - C_w) / m in each particle layer next to the walls and
in the bulk (the fluctuation-dissipation partner of the wall pairs' conductance).
"""

import dataclasses
import math

import numpy as np

from warpsph.measure import block_mean
from warpsph.oscillations import fit_damped_oscillation
from warpsph.params import Param
from warpsph.scenario import Check, Scenario
from warpsph.scenarios.channel import CHANNEL, WALL, channel_setup
from warpsph.scenarios.fluctuations import CONCENTRATION, concentration_setup
from warpsph.terms.buoyancy import Buoyancy
from warpsph.terms.diffusion import Diffusion
from warpsph.terms.random_flux import RandomFlux
from warpsph.terms.solute_walls import SoluteWalls

SOLUTE = {**{k: v for k, v in CHANNEL.items() if k not in ("t_out", "slip_length", "viscosity_ratio")},
          "n_across": Param(20, "", "fluid particles across the channel", low=4, high=4096),
          "diffusivity": Param(1e-6, "m^2/s", "solute diffusion coefficient D", low=0.0, low_open=True),
          "c_bottom": Param(0.8, "", "solute mass fraction held at the bottom wall (neumann: the mean)", low=0.0,
                            high=1.0),
          "c_top": Param(0.2, "", "solute mass fraction held at the top wall (dirichlet)", low=0.0, high=1.0),
          "dt_over_limit": Param(0.5, "", "time step / its smallest stability limit", low=0.0, low_open=True,
                                 high=1.0)}
CHANNEL_PARAMS = {**SOLUTE,
                  "walls": Param("dirichlet", "", "the walls' solute condition: both held (dirichlet), no flux at "
                                 "either (neumann), the bottom held and no flux at the top (mixed)",
                                 choices=("dirichlet", "neumann", "mixed")),
                  "amplitude": Param(0.1, "", "the slowest mode's initial amplitude", low=0.0, high=0.5),
                  "decay_times": Param(6.0, "", "the run's length in decay times 1 / lambda", low=0.0, low_open=True),
                  "frames": Param(30, "", "frames stored, evenly spaced in time", low=4, high=100000)}


def add_solute(setup, p, terms):
    """The diffusion and ``terms`` added to the channel's model, the time step a fraction of the
    smallest limit (in place)."""
    setup.model = setup.model.replace(terms=list(setup.model.terms) + [Diffusion(diffusivity=p["diffusivity"]), *terms])
    setup.dt = p["dt"] or p["dt_over_limit"] * min(setup.model.dt_limits().values())


def walls_held(p) -> tuple:
    return {"dirichlet": (("bottom", p["c_bottom"]), ("top", p["c_top"])), "neumann": (),
            "mixed": (("bottom", p["c_bottom"]),)}[p["walls"]]


def exact_solution(p):
    """(steady(y), mode(y), lambda [1/s]) of the channel's walls."""
    L, D = p["width"], p["diffusivity"]
    if p["walls"] == "dirichlet":
        return (lambda y: p["c_bottom"] + (p["c_top"] - p["c_bottom"]) * y / L,
                lambda y: np.sin(math.pi * y / L), D * (math.pi / L) ** 2)
    if p["walls"] == "neumann":
        return lambda y: np.full_like(y, p["c_bottom"]), lambda y: np.cos(math.pi * y / L), D * (math.pi / L) ** 2
    return (lambda y: np.full_like(y, p["c_bottom"]), lambda y: np.sin(0.5 * math.pi * y / L),
            D * (0.5 * math.pi / L) ** 2)


def solute_channel_setup(p):
    steady, mode, rate = exact_solution(p)
    # at rest the sound speed only sets dt: 1e-3 D / dx keeps the diffusive limit in charge
    s = channel_setup({**p, "slip_length": 0.0, "viscosity_ratio": 1.0, "t_out": (1.0,)},
                      v_max=1e-3 * p["diffusivity"] * p["n_across"] / p["width"], force=0.0, wall_speed=0.0)
    add_solute(s, p, [SoluteWalls(held=walls_held(p))] if walls_held(p) else [])
    y = s.particles["x"][:, 1]
    held = dict(walls_held(p))
    s.particles["conc"] = np.where(s.particles["phase"] == WALL, np.where(y < 0, held.get("bottom", 0.0),
                                                                          held.get("top", 0.0)),
                                   steady(y) + p["amplitude"] * mode(y))
    s.t_out = tuple(np.arange(1, p["frames"] + 1) * p["decay_times"] / (rate * p["frames"]))
    return s


def fluid_frames(frames):
    """(times, y, C, m) of the fluid particles over the frames."""
    g = frames["particles/all"]
    fluid = g["body/value"][0] < 0
    return (g["position/time"][:], g["position/value"][:, fluid, 1].astype(np.float64),
            g["concentration/value"][:, fluid].astype(np.float64), g["mass"][fluid].astype(np.float64))


def solute_channel_analyse(p, frames) -> dict:
    """At each output: the relative L2 error of C against the exact solution, over the variation of
    the steady profile (dirichlet) or of the initial one (the others), ||c - its mean||; the mode's
    projection; the decay rate fitted to the projections while above 1% of the start (4.6 decay
    times: float32 rounding leaves a floor of about 1e-5 of C's variation, which late points would
    weigh); the largest relative drift of sum m C."""
    steady, mode, rate = exact_solution(p)
    times, y, c, m = fluid_frames(frames)
    errors, amplitudes = [], []
    for t, yk, ck in zip(times, y, c):
        exact = steady(yk) + p["amplitude"] * math.exp(-rate * t) * mode(yk)
        scale = steady(yk) if p["walls"] == "dirichlet" else steady(yk) + p["amplitude"] * mode(yk)
        errors.append(float(np.linalg.norm(ck - exact) / np.linalg.norm(scale - scale.mean())))
        amplitudes.append(float(np.sum((ck - steady(yk)) * mode(yk)) / np.sum(mode(yk) ** 2)))
    a = np.array(amplitudes)
    keep = np.cumprod(a > 0.01 * p["amplitude"]).astype(bool)
    fitted = -np.polyfit(times[keep], np.log(a[keep]), 1)[0]
    solute = c @ m
    return {"time": times, "l2_error": np.array(errors), "mode_amplitude": a, "decay_rate": float(fitted),
            "exact_rate": rate, "solute_drift": float(np.max(np.abs(solute - solute[0])) / solute[0])}


RATE_BOUND = 0.02  # the issue's: the slowest mode's decay rate within 2%
PROFILE_BOUND = 0.005  # the issue's: the steady profile within 0.5% (relative L2)
SOLUTE_DRIFT_BOUND = 1e-6  # the issue's: a Neumann wall's solute mass over 1e4 steps


def solute_channel_check(p, results):
    walls = {"dirichlet": "C held at both walls", "neumann": "no flux at either wall",
             "mixed": "C held at the bottom, no flux at the top"}[p["walls"]]
    checks = [Check(f"|lambda fitted / lambda - 1| of the slowest mode ({walls})",
                    abs(results["decay_rate"] / results["exact_rate"] - 1), RATE_BOUND, "exp(-lambda t), lambda = D "
                    + ("pi^2 / (4 L^2)" if p["walls"] == "mixed" else "pi^2 / L^2"))]
    if p["walls"] == "dirichlet":
        checks.append(Check(f"relative L2 error of C at t = {results['time'][-1]:.4g} s, {p['decay_times']:g} decay "
                            "times", float(results["l2_error"][-1]), PROFILE_BOUND,
                            "the linear profile between the held walls (the transient down to "
                            f"{p['amplitude'] * math.exp(-p['decay_times']):.2g})"))
    if p["walls"] == "neumann":
        checks.append(Check("largest |sum m C - its initial value| / the initial value", results["solute_drift"],
                            SOLUTE_DRIFT_BOUND, "conservation: no flux through the walls"))
    return checks


SOLUTE_CHANNEL = Scenario("solute_channel", "a solute between walls that hold a concentration or pass no flux",
                          CHANNEL_PARAMS, solute_channel_setup, solute_channel_analyse, solute_channel_check)


NOISE_PARAMS = {**SOLUTE,
                "n_across": Param(16, "", "fluid particles across the channel", low=8, high=4096),
                "n_along": Param(16, "", "particles along x (and z in 3D)", low=8, high=4096),
                "dt_over_limit": Param(0.1, "", "time step / its smallest stability limit (explicit Euler inflates "
                                       "the variance by about D k^2 dt / 2 over the modes: +2% at 0.1, +9% at 0.5)",
                                       low=0.0, low_open=True, high=1.0),
                "c_wall": Param(0.3, "", "solute mass fraction held at both walls (and the fluid's at the start)",
                                low=0.0, high=1.0),
                "molecules_per_particle": Param(1000.0, "", "N_m = m / m0, m0 the solute molecular mass", low=0.0,
                                                low_open=True),
                "seed": Param(1, "", "run seed (Philox key of every random number)", low=0),
                "steps_per_frame": Param(50, "", "steps between frames", low=1, high=10000),
                "frames": Param(300, "", "frames stored", low=20, high=100000),
                "equilibrate": Param(0.1, "", "fraction of the frames left out of the statistics", low=0.0,
                                     high=0.9)}
NOISE_LAYERS = 3  # particle layers next to each wall with a variance of their own


def solute_wall_noise_setup(p):
    s = channel_setup({**p, "slip_length": 0.0, "viscosity_ratio": 1.0, "t_out": (1.0,)},
                      v_max=1e-3 * p["diffusivity"] * p["n_across"] / p["width"], force=0.0, wall_speed=0.0)
    mass = p["rho0"] * (p["width"] / p["n_across"]) ** p["dim"]
    add_solute(s, p, [RandomFlux(solute_mass=mass / p["molecules_per_particle"]),
                                               SoluteWalls(held=(("bottom", p["c_wall"]), ("top", p["c_wall"])))])
    s.particles["conc"] = np.full(len(s.particles["x"]), p["c_wall"])
    s.t_out = tuple(np.arange(1, p["frames"] + 1) * p["steps_per_frame"] * s.dt)
    return s


def solute_wall_noise_analyse(p, frames) -> dict:
    """N_m <(C - C_w)^2> / (C_w (1 - C_w)) in layers k dx <= distance to the nearer wall < (k + 1) dx,
    k < 3, and in the bulk beyond, each the mean over the frames after ``equilibrate`` with its
    block standard error."""
    times, y, c, _ = fluid_frames(frames)
    keep = np.arange(len(times)) >= p["equilibrate"] * len(times)
    dx, L = p["width"] / p["n_across"], p["width"]
    distance = np.minimum(y, L - y)[keep]
    scaled = p["molecules_per_particle"] * (c[keep] - p["c_wall"]) ** 2 / (p["c_wall"] * (1 - p["c_wall"]))
    edges = [k * dx for k in range(NOISE_LAYERS + 1)] + [L]
    series = np.stack([np.nanmean(np.where((distance >= a) & (distance < b), scaled, np.nan), axis=1)
                       for a, b in zip(edges[:-1], edges[1:])], axis=1)
    mean, error = block_mean(series)
    return {"variance_over_prediction": mean, "variance_error": error, "frames_used": int(keep.sum())}


VARIANCE_BOUND = 0.05  # each layer's variance: explicit Euler's +2% at dt_over_limit = 0.1 and 3 standard errors (1%)


def solute_wall_noise_check(p, results):
    v = results["variance_over_prediction"]
    return [Check(f"largest |N_m <(C - C_w)^2> / (C_w (1 - C_w)) - 1| of the first {NOISE_LAYERS} layers at the "
                  "walls and of the bulk", float(np.max(np.abs(v - 1))), VARIANCE_BOUND,
                  "the equilibrium variance m0 C_w (1 - C_w) / m, the wall pairs' random flux its partner")]


SOLUTE_WALL_NOISE = Scenario("solute_wall_noise", "the solute's equilibrium fluctuations between walls that hold it",
                             NOISE_PARAMS, solute_wall_noise_setup, solute_wall_noise_analyse, solute_wall_noise_check)


MODES_PARAMS = {**CONCENTRATION,
                "n_side": Param(64, "", "particles along each side", low=8, high=4096),
                # at h = 1.5 dx the operator's quadrature error is small beside its dispersion at k h = 0.44 (m = 3)
                "h_over_dx": dataclasses.replace(CONCENTRATION["h_over_dx"], default=1.5),
                "molecules_per_particle": dataclasses.replace(CONCENTRATION["molecules_per_particle"], default=1e5),
                "kT": Param(4.11e-21, "J", "thermal energy kB T (random stress)", low=0.0, low_open=True),
                "c0": Param(0.5, "", "mean solute mass fraction", low=0.0, high=1.0),
                "amplitude": Param(0.05, "", "initial amplitude of each mode", low=0.0, low_open=True, high=0.15),
                "modes": Param(3, "", "modes sin(m k1 x), m = 1 ... modes, k1 = 2 pi / side", low=1, high=8),
                "t_end": Param(6e-5, "s", "simulated time (0.58 decay times of m = 1)", low=0.0, low_open=True),
                "frames": Param(50, "", "frames stored, evenly spaced in time", low=4, high=100000)}


def solute_modes_setup(p):
    s = concentration_setup(p)
    x = s.particles["x"][:, 0]
    k1 = 2 * math.pi / (p["n_side"] * p["dx"])
    s.particles["conc"] = p["c0"] + p["amplitude"] * sum(np.sin(m * k1 * x) for m in range(1, p["modes"] + 1))
    return s


def solute_modes_analyse(p, frames) -> dict:
    """Each mode's amplitude (2 / N) sum (C - c0) sin(m k1 x) over the frames, its decay rate
    fitted while above a quarter of the start (the thermal scatter about 1e-3 of it), over
    D k^2; the particles' own diffusion D_self = <|x(t) - x(0)|^2> / (2 d t) at the end (the
    frames' displacements summed across the periodic box)."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    x = g["position/value"][:].astype(np.float64)
    c = g["concentration/value"][:].astype(np.float64)
    side = p["n_side"] * p["dx"]
    k1 = 2 * math.pi / side
    ratios, amplitudes = [], []
    for m in range(1, p["modes"] + 1):
        a = 2 * np.mean((c - p["c0"]) * np.sin(m * k1 * x[..., 0]), axis=1)
        keep = np.cumprod(a > 0.25 * p["amplitude"]).astype(bool)
        rate = -np.polyfit(times[keep], np.log(a[keep]), 1)[0]
        ratios.append(rate / (p["diffusivity"] * (m * k1) ** 2))
        amplitudes.append(a)
    step = np.diff(x, axis=0)
    step -= side * np.round(step / side)
    moved = step.sum(axis=0)[:, :p["dim"]]
    d_self = float(np.mean(np.sum(moved ** 2, axis=1)) / (2 * p["dim"] * (times[-1] - times[0])))
    return {"time": times, "mode_amplitudes": np.array(amplitudes), "rate_over_d_k2": np.array(ratios),
            "self_diffusion_over_d": d_self / p["diffusivity"]}


MODE_RATE_BOUND = 0.03  # the issue's: each mode's decay within 3%


def solute_modes_check(p, results):
    d_eff = 1 + results["self_diffusion_over_d"]
    return [Check(f"largest |rate / (D_eff k^2) - 1| of the modes m k1, m = 1 ... {p['modes']} (D_eff = D + D_self = "
                  f"{d_eff:.4g} D)", float(np.max(np.abs(results["rate_over_d_k2"] / d_eff - 1))), MODE_RATE_BOUND,
                  "exp(-D_eff k^2 t) in the fluid at kB T, D_self the particles' own diffusion")]


SOLUTE_MODES = Scenario("solute_modes", "concentration modes decaying in a fluid at kB T (random stress and flux)",
                        MODES_PARAMS, solute_modes_setup, solute_modes_analyse, solute_modes_check)


WAVES_PARAMS = {**SOLUTE,
                "n_across": Param(16, "", "fluid particles across the channel", low=8, high=4096),
                "wavelength": Param(2.0, "", "the wave's length along x over L (the periodic length)", low=0.25,
                                    high=64.0),
                "nu": Param(2e-7, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
                "diffusivity": Param(2e-8, "m^2/s", "solute diffusion coefficient D", low=0.0, low_open=True),
                "g": Param(36.0, "m/s^2", "gravity, along -y", low=0.0, low_open=True),
                "beta": Param(0.1 / 0.6, "", "solutal expansion (1 / rho0) d rho / d C", low=0.0, low_open=True),
                "amplitude": Param(1e-4, "m/s", "the mode's initial vertical velocity amplitude", low=0.0,
                                   low_open=True),
                "sound_over_nl": Param(5.0, "", "sound speed c / (N L): the wave's phase speed is at most N / k",
                                       low=1.0, high=100.0),
                "periods": Param(2.0, "", "the run's length in wave periods", low=0.5, high=100.0),
                "frames": Param(80, "", "frames stored, evenly spaced in time", low=8, high=100000)}


def stratification(p) -> dict:
    """N [1/s], k_x, k [1/m] of the mode sin(k_x x) sin(pi y / L), and its frequency sqrt(N^2 k_x^2 /
    k^2 - ((nu - D) k^2 / 2)^2) and damping (nu + D) k^2 / 2 [1/s]."""
    L = p["width"]
    n2 = p["g"] * p["beta"] * abs(p["c_bottom"] - p["c_top"]) / L
    kx, m = 2 * math.pi / (p["wavelength"] * L), math.pi / L
    k2 = kx ** 2 + m ** 2
    omega2 = n2 * kx ** 2 / k2 - ((p["nu"] - p["diffusivity"]) * k2 / 2) ** 2
    return {"N": math.sqrt(n2), "kx": kx, "m": m, "k2": k2, "omega": math.sqrt(max(omega2, 0.0)),
            "gamma": (p["nu"] + p["diffusivity"]) * k2 / 2, "N_over_nu_k2": math.sqrt(n2) / (p["nu"] * k2)}


def internal_waves_setup(p):
    """Free-slip walls (the mode is exact between them) holding C_bottom and C_top, the solute's
    steady linear profile (held out of the buoyancy as C_ref(y), with its hydrostatic pressure), the
    mode's streamfunction psi = (amplitude / k_x) sin(k_x x) sin(pi y / L)."""
    w = stratification(p)
    sound = p["sound_over_nl"] * w["N"] * p["width"]
    along = round(p["wavelength"] * p["n_across"])
    s = channel_setup({**p, "slip_length": math.inf, "viscosity_ratio": 1.0, "viscous_form": "morris",
                       "n_along": along, "t_out": (1.0,)}, v_max=sound * p["mach"], force=0.0, wall_speed=0.0)
    add_solute(s, p, [SoluteWalls(held=(("bottom", p["c_bottom"]), ("top", p["c_top"]))),
                        Buoyancy(g=(0.0, -p["g"], 0.0), beta=p["beta"], c_ref=p["c_bottom"],
                                 c_ref_gradient=(0.0, (p["c_top"] - p["c_bottom"]) / p["width"], 0.0))])
    x, y = s.particles["x"][:, 0], s.particles["x"][:, 1]
    fluid = s.particles["phase"] != WALL
    s.particles["conc"] = np.where(fluid, p["c_bottom"] + (p["c_top"] - p["c_bottom"]) * np.clip(y / p["width"], 0, 1),
                                   np.where(y < 0, p["c_bottom"], p["c_top"]))
    a = p["amplitude"]
    s.particles["v"][fluid, 0] = (a * w["m"] / w["kx"]) * np.sin(w["kx"] * x[fluid]) * np.cos(w["m"] * y[fluid])
    s.particles["v"][fluid, 1] = -a * np.cos(w["kx"] * x[fluid]) * np.sin(w["m"] * y[fluid])
    period = 2 * math.pi / w["omega"]
    s.t_out = tuple(np.arange(1, p["frames"] + 1) * p["periods"] * period / p["frames"])
    return s


def internal_waves_analyse(p, frames) -> dict:
    """The mode's vertical velocity, the projection of v_y on cos(k_x x) sin(pi y / L), at each
    output; its frequency and damping fitted (warpsph.oscillations) against the linear theory."""
    w = stratification(p)
    g = frames["particles/all"]
    fluid = g["body/value"][0] < 0
    x = g["position/value"][:, fluid].astype(np.float64)
    v = g["velocity/value"][:, fluid, 1].astype(np.float64)
    shape = np.cos(w["kx"] * x[..., 0]) * np.sin(w["m"] * x[..., 1])
    a = np.sum(v * shape, axis=1) / np.sum(shape ** 2, axis=1)
    times = g["velocity/time"][:]
    fit = fit_damped_oscillation(times, a)
    return {"time": times, "mode_velocity": a, **{f"fit_{k}": v for k, v in fit.items()},
            **{f"theory_{k}": v for k, v in w.items()}}


FREQUENCY_BOUND = 0.05  # the issue's: the internal wave's frequency within 5%


def internal_waves_check(p, results):
    return [Check(f"|omega fitted / omega - 1| of the mode k_x L = {results['theory_kx'] * p['width']:.3g}, N = "
                  f"{results['theory_N']:.3g} 1/s = {results['theory_N_over_nu_k2']:.3g} nu k^2",
                  abs(results["fit_omega"] / results["theory_omega"] - 1), FREQUENCY_BOUND,
                  "the damped internal wave, omega^2 = N^2 k_x^2 / k^2 - ((nu - D) k^2 / 2)^2")]


INTERNAL_WAVES = Scenario("internal_waves", "internal waves in a linearly stratified solution between held walls",
                          WAVES_PARAMS, internal_waves_setup, internal_waves_analyse, internal_waves_check)
