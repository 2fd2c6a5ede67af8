"""Start-up plane Poiseuille and Couette flow (Morris, Fox and Zhu 1997).

x runs along the channel (periodic), y across it between two solid bodies, the half-spaces
y < 0 and y > L (warpsph.geometry; no-slip by the walls term), z periodic in 3D.
The fluid starts at rest; Poiseuille is driven by a body force F along x, Couette by the top
wall, a body moving at v0 along x from t = 0. The result is the relative L2 error of v_x against
the series; the check bounds it by 2% at every output and 0.75% at the steady state. The
defaults are the Morris case, 40 across (about 10 s on one CPU core). With ``viscosity_ratio``
mu_b / mu_a != 1 the upper half (y > L/2) is a second fluid b of the same density and nu_b =
viscosity_ratio nu: the reference is then the layered start-up (warpsph.analytic.layered_startup,
its steady state in closed form). ``thermal_channel``: the
fluid at rest between the walls with the random stress at kB T; its result is the kinetic
temperature in each of the first three particle layers next to each wall and in the bulk, with
its statistical error; the check bounds each within 3% of kB T.
"""

import math

import numpy as np

from warpsph.analytic import (couette_startup, layered_startup, layered_steady, poiseuille_startup, relative_l2,
                              slip_couette_steady, slip_poiseuille_startup)
from warpsph.domain import Domain
from warpsph.geometry import Body, HalfSpace
from warpsph.kernels.smoothing import get_kernel
from warpsph.measure import block_mean, layer_temperatures
from warpsph.model import Fluid, Model, Phase
from warpsph.params import Param, ParameterError, output_times
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.terms.body_force import BodyForce
from warpsph.terms.common import COMMON, fluid_terms
from warpsph.terms.random_stress import RandomStress
from warpsph.terms.walls import Walls

FLUID, WALL, UPPER = 0, 1, 2  # UPPER: fluid b, the upper layer of a two-layer channel

CHANNEL = {
    **COMMON,
    "n_across": Param(40, "", "fluid particles across the channel", low=4, high=4096),
    "width": Param(1e-3, "m", "channel width L", low=0.0, low_open=True),
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
    "t_out": output_times((0.0225, 0.1125, 0.225, 1.0)),
    "slip_length": Param(0.0, "m", "Navier slip length l of both walls (0: no slip, inf: free slip)", low=0.0,
                         infinite=True),
    "viscosity_ratio": Param(1.0, "", "mu_b / mu_a: the upper half y > L/2 a fluid b of the same density and "
                             "nu_b = viscosity_ratio nu (1: one fluid)", low=0.0, low_open=True, high=1e4),
}

POISEUILLE_PARAMS = {**CHANNEL, "force": Param(2e-4, "m/s^2", "body force along x", low=0.0, low_open=True)}
WALL_SPEED = Param(2.5e-5, "m/s", "top wall speed along x", low=0.0, low_open=True)
TOP_WALL = Param("moves", "", "how the top wall's speed is made: its particles move (moves), or its surface slides "
                 "along itself while they stay (slides: Body.slide)", choices=("moves", "slides"))
COUETTE_PARAMS = {**CHANNEL, "wall_speed": WALL_SPEED, "top_wall": TOP_WALL}


def channel_setup(p: dict, *, v_max: float, force: float, wall_speed: float, kT: float = 0.0,
                  top_wall: str = "moves") -> Setup:
    """Fluid between two solid half-spaces, y < 0 (``bottom``) and y > L (``top``, at ``wall_speed``
    along x: its particles move, or with ``top_wall`` "slides" its surface slides), each filled
    ceil(r_c / dx) layers deep; periodic along x (and z); the random stress at ``kT`` > 0."""
    dim, L = p["dim"], p["width"]
    dx = L / p["n_across"]
    h = p["h_over_dx"] * dx
    support = get_kernel(p["kernel"]).support(h)
    layers = math.ceil(support / dx)
    length = p.get("n_along", 2 * layers + 2) * dx  # periodic length >= 2 r_c
    domain = Domain(lo=(0.0, -layers * dx, 0.0), hi=(length, L + layers * dx, length if dim == 3 else 0.0),
                    periodic=(True, False, dim == 3))
    layered = p["viscosity_ratio"] != 1
    if layered and p["slip_length"] > 0:
        raise ParameterError(f"parameter 'viscosity_ratio' = {p['viscosity_ratio']:g} is not allowed with slip_length "
                             f"= {p['slip_length']:g} m: the two-layer channel has no-slip walls; allowed: "
                             "viscosity_ratio = 1, or slip_length = 0")
    phases = (Phase("fluid"), Phase("wall", solid=True)) + ((Phase("b", nu=p["viscosity_ratio"] * p["nu"]),)
                                                            if layered else ())
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=h, dx=dx, rho0=p["rho0"], sound_speed=v_max / p["mach"], v_max=v_max,
                  phases=phases, seed=p.get("seed", 0))
    bodies = (Body("bottom", HalfSpace((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), slip=p["slip_length"]),
              Body("top", HalfSpace((0.0, L, 0.0), (0.0, -1.0, 0.0)), slip=p["slip_length"],
                   **{"velocity" if top_wall == "moves" else "slide": (wall_speed, 0.0, 0.0)}))
    particles, filling = solid_and_fluid(bodies, domain, fluid, solid_phase=WALL,
                                         fluid_phase=lambda x: np.where(layered & (x[:, 1] > L / 2), UPPER, FLUID))
    terms = fluid_terms(p, nu=p["nu"]) + [Walls(bodies=bodies)]
    terms += [BodyForce(g=(force, 0.0, 0.0))] if force else []
    terms += [RandomStress(kT=kT)] if kT > 0 else []
    return Setup(particles=particles, model=Model(fluid=fluid, terms=terms), domain=domain, t_out=p["t_out"],
                 dt=p["dt"], porosity=(filling.porosity, filling.geometric_porosity))


def profile_errors(frames, reference) -> dict:
    """Relative L2 error of v_x of the fluid particles against ``reference(y, t)`` at each stored t > 0."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    errors = []
    for k, t in enumerate(times):
        if t <= 0:
            continue
        fluid = g["species/value"][k] != WALL
        y = g["position/value"][k][fluid, 1]
        errors.append(relative_l2(g["velocity/value"][k][fluid, 0], reference(y, t)))
    return {"time": times[times > 0], "l2_error": np.array(errors)}


def poiseuille_setup(p):
    if math.isinf(p["slip_length"]):
        raise ParameterError("slip_length = inf: Poiseuille flow between free-slip walls has no steady state; "
                             "allowed: a finite slip length >= 0")
    v_max = p["force"] * p["width"] ** 2 / (8 * p["nu"]) * (1 + 4 * p["slip_length"] / p["width"])
    if p["viscosity_ratio"] != 1:
        v_max = float(np.max(layered(p, force=p["force"], wall_speed=0.0)(np.linspace(0, p["width"], 201), math.inf)))
    return channel_setup(p, v_max=v_max, force=p["force"], wall_speed=0.0)


def layered(p: dict, *, force: float, wall_speed: float):
    """reference(y, t) of the two-layer channel: its start-up, or at t = inf its steady profile."""
    nus = {"nu_a": p["nu"], "nu_b": p["viscosity_ratio"] * p["nu"], "width": p["width"]}

    def reference(y, t):
        if math.isinf(t):
            return layered_steady(y, force=force, wall_speed=wall_speed, **nus)
        return layered_startup(y, t, force=force, wall_speed=wall_speed, **nus)

    return reference


def poiseuille_analyse(p, frames):
    if p["viscosity_ratio"] != 1:
        return profile_errors(frames, layered(p, force=p["force"], wall_speed=0.0))
    if p["slip_length"] > 0:
        return profile_errors(frames, lambda y, t: slip_poiseuille_startup(y, t, force=p["force"], nu=p["nu"],
                                                                           width=p["width"], slip=p["slip_length"]))
    return profile_errors(frames, lambda y, t: poiseuille_startup(y, t, force=p["force"], nu=p["nu"], width=p["width"]))


STARTUP_BOUND, STEADY_BOUND = 0.02, 0.0075  # the bounds (docs/channels.md: 2e-2, steady 7.5e-3)
SLIP_STEADY_BOUND = 0.01  # docs/solids-and-slip.md: the steady slip channels, 1% at 40 across
MORRIS = "the start-up series of Morris, Fox and Zhu (1997)"


def startup_checks(p, results, reference: str) -> list:
    """The largest relative L2 error of v_x over the outputs (bound 2%) and, without slip where
    the last output is at the steady state (t >= L^2 / nu: the slowest mode down by e^-pi^2), its
    error (0.75%); L^2 / nu of the smaller nu of a two-layer channel."""
    t, e = results["time"], results["l2_error"]
    checks = [Check(f"largest relative L2 error of v_x at t = {', '.join(f'{x:g}' for x in t)} s", float(np.max(e)),
                    STARTUP_BOUND, reference)]
    if p["slip_length"] == 0 and t[-1] >= p["width"] ** 2 / (p["nu"] * min(1.0, p["viscosity_ratio"])):
        checks.append(Check(f"relative L2 error of v_x at the steady state, t = {t[-1]:g} s", float(e[-1]),
                            STEADY_BOUND, reference))
    return checks


LAYERED = "the two-layer start-up (finite volumes, exact in time; its steady state in closed form)"


def poiseuille_check(p, results):
    if p["viscosity_ratio"] != 1:
        return startup_checks(p, results, LAYERED)
    if p["slip_length"] > 0:
        return startup_checks(p, results, f"the start-up series with Navier slip l = {p['slip_length']:g} m")
    return startup_checks(p, results, MORRIS)


def couette_setup(p):
    return channel_setup(p, v_max=p["wall_speed"], force=0.0, wall_speed=p["wall_speed"], top_wall=p["top_wall"])


def couette_analyse(p, frames):
    """Against the start-up series, or with slip against the steady profile (at every output: the
    runs that check it go on to the steady state)."""
    if p["viscosity_ratio"] != 1:
        return profile_errors(frames, layered(p, force=0.0, wall_speed=p["wall_speed"]))
    if p["slip_length"] > 0:
        return profile_errors(frames, lambda y, t: slip_couette_steady(y, wall_speed=p["wall_speed"], width=p["width"],
                                                                       slip=p["slip_length"]))
    return profile_errors(frames, lambda y, t: couette_startup(y, t, wall_speed=p["wall_speed"], nu=p["nu"],
                                                               width=p["width"]))


def couette_check(p, results):
    """With slip, the last output against the steady slip profile (the run must reach it)."""
    if p["viscosity_ratio"] != 1:
        return startup_checks(p, results, LAYERED)
    if p["slip_length"] > 0:
        return [Check(f"relative L2 error of v_x at t = {results['time'][-1]:g} s", float(results["l2_error"][-1]),
                      SLIP_STEADY_BOUND, f"the steady Couette profile with Navier slip l = {p['slip_length']:g} m")]
    return startup_checks(p, results, MORRIS)


THERMAL_PARAMS = {**CHANNEL,
                  "n_across": Param(20, "", "fluid particles across the channel", low=8, high=4096),
                  "n_along": Param(32, "", "particles along x (and z in 3D)", low=8, high=4096),
                  "kT": Param(4.11e-21, "J", "thermal energy kB T", low=0.0, low_open=True),
                  "seed": Param(1, "", "run seed (Philox key of every random number)", low=0),
                  "steps_per_frame": Param(5, "", "steps between frames", low=1, high=10000),
                  "frames": Param(600, "", "frames stored", low=20, high=100000),
                  "equilibrate": Param(0.2, "", "fraction of the frames left out of the statistics", low=0.0,
                                       high=0.9),
                  "wall_speed": Param(0.0, "m/s", "speed U of the top wall's surface sliding along x (the fluid "
                                      "starts in the steady shear U y / L, taken out of the temperature)", low=0.0)}
THERMAL_LAYERS = 3  # particle layers next to each wall with a temperature of their own


def thermal_channel_setup(p):
    dx = p["width"] / p["n_across"]
    v_th = math.sqrt(p["kT"] / (p["rho0"] * dx ** p["dim"]))
    s = channel_setup({**p, "t_out": (1.0,)}, v_max=4 * v_th + p["wall_speed"], force=0.0,
                      wall_speed=p["wall_speed"], kT=p["kT"], top_wall="slides")
    fluid = s.particles["body"] < 0
    s.particles["v"][fluid, 0] = p["wall_speed"] * s.particles["x"][fluid, 1] / p["width"]
    dt = min(s.model.dt_limits().values())
    s.t_out = tuple(np.arange(1, p["frames"] + 1) * p["steps_per_frame"] * dt)
    return s


def thermal_channel_analyse(p, frames) -> dict:
    """m <v_a^2> / kB T (per component) in layers k dx <= distance to the wall < (k + 1) dx, k < 3,
    of each wall (``bottom``, ``top``), in a two-layer channel on each side of the interface at L/2
    too (``interface_a``, ``interface_b``), and in the bulk (3 dx from them all), each the mean over
    the frames after ``equilibrate`` with its block standard error."""
    g = frames["particles/all"]
    keep = np.arange(len(g["position/time"])) >= p["equilibrate"] * len(g["position/time"])
    x, v = g["position/value"][keep], g["velocity/value"][keep].astype(np.float64)
    fluid = g["body/value"][0] < 0
    dx, L = p["width"] / p["n_across"], p["width"]
    v[..., 0] -= p["wall_speed"] * x[..., 1] / L  # the steady shear of a sliding top wall
    y = np.where(fluid[None], x[..., 1], np.nan)
    edges = np.arange(THERMAL_LAYERS + 1) * dx
    out = {}
    near = {"bottom": y, "top": L - y}
    if p["viscosity_ratio"] != 1:
        near.update(interface_a=L / 2 - y, interface_b=y - L / 2)
    for where, distance in near.items():
        series = layer_temperatures(np.where((distance >= 0) & (distance < L / 2), distance, np.nan), v, g["mass"][:],
                                    p["kT"], p["dim"], edges)
        out[f"{where}_temperature"], out[f"{where}_error"] = block_mean(series)
    nearest = np.min([np.abs(d) for d in near.values()], axis=0)
    bulk = layer_temperatures(nearest, v, g["mass"][:], p["kT"], p["dim"], [THERMAL_LAYERS * dx, L])
    out["bulk_temperature"], out["bulk_error"] = block_mean(bulk)
    out["frames_used"] = int(keep.sum())
    return out


THERMAL_BOUND = 0.03  # docs/channels.md: the thermal-walls rows, 3% of kB T


def thermal_channel_check(p, results):
    """Equipartition in every layer and component: m <v_a^2> = kB T."""
    where = [k[:-len("_temperature")] for k in results if k.endswith("_temperature")]
    t = np.concatenate([np.ravel(results[f"{w}_temperature"]) for w in where])
    return [Check(f"largest |m <v_a^2> / kB T - 1| of the first {THERMAL_LAYERS} layers at each wall"
                  + (" and on each side of the interface" if "interface_a" in where else "") + " and of the bulk, each "
                  "component", float(np.max(np.abs(t - 1))), THERMAL_BOUND, "equipartition, m <v_a^2> = kB T")]


POISEUILLE = Scenario("poiseuille", "start-up plane Poiseuille flow (Morris et al. 1997)", POISEUILLE_PARAMS,
                      poiseuille_setup, poiseuille_analyse, poiseuille_check)
COUETTE = Scenario("couette", "start-up plane Couette flow (Morris et al. 1997)", COUETTE_PARAMS,
                   couette_setup, couette_analyse, couette_check)
THERMAL_CHANNEL = Scenario("thermal_channel", "fluid at rest between walls at kB T: the temperature next to the walls",
                           THERMAL_PARAMS, thermal_channel_setup, thermal_channel_analyse,
                           thermal_channel_check)
