"""Two fluids with pairwise-force surface tension (PF-SPH; seed slides 16-22).

``slab``: a periodic 2D/3D box with a band of fluid a across the middle (|y - L_y/2| < L_y/4) in
fluid b: two flat interfaces normal to y, the Kirkwood-Buff set-up sigma = (L_y/2)<P_yy - P_xx>.
Strengths s_ab come from sigma and theta0 (warpsph.pairwise_parameters); the equation of state carries a
background pressure equal and opposite to the bulk pressure of the pairwise force, so the
initial lattice starts near equilibrium. The pressure tensor of a stored frame is the virial of
a solver set to that frame's particles (``frame_stresses``).

``drop``: a square (cube) of fluid a relaxing to a circular (spherical) drop in fluid b, periodic.
``wall_drop``: a block of fluid a on the bottom of two solid walls (fluid b elsewhere), periodic
along x (and z), spreading or beading up to the static contact angle theta0.
``layers``: fluid a below fluid b between two solid walls, under gravity along -y: hydrostatic,
dP/dy = -rho_k g in each layer.

Each default is a validated setting (docs/multiphase.md) and its check takes that study's bound:
the slab (gaussian shape, 870 steps) sigma_KB within 5% of sigma (15% with ``shape = cosine``,
which settles after about 2500 steps: ``--set shape=cosine --set t_out=0.04,0.045,0.05``); the
layers dP/dy within 1% of -rho g at each output. Two defaults are the studies' runs cut short
(each takes about a minute on one CPU core). ``wall_drop``: the contact-angles-r12 study's drop
at theta0 = 60 (R = 12 dx, from a block, with the random stress that frees the contact line) to
4000 of its 6000 steps, the mean angle of the last fifth within 5 degrees of theta0 (the study's
stored series at this setting: 59 +- 1 over steps 3400-4000); the study's length is
``--set t_out=0.0275,0.055,0.0825``. ``drop``: the young-laplace study's R = 10 dx drop to 4070
steps of its 80000, where the jump still rings with the box's sound waves (its stored series
settle only after about 36000): the mean over the second half within 5% of sigma / R plus three
standard errors of that mean; the study's length is ``--set t_out=0.6,0.7,0.8,0.9,1,1.1``.
"""

import math
import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import Body, HalfSpace, lattice
from warpsph.measure import block_mean, contact_angle, laplace_jump, layer_temperatures, normal_pressure_profile
from warpsph.model import Fluid, Model, Phase
from warpsph.pairwise_parameters import pairwise_strengths
from warpsph.params import Param, ParameterError, output_times
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.startup import start
from warpsph.terms.body_force import BodyForce
from warpsph.terms.common import COMMON, fluid_terms
from warpsph.terms.pairwise import Pairwise
from warpsph.terms.random_stress import RandomStress
from warpsph.terms.walls import Walls

FLUID_A, FLUID_B, SOLID = 0, 1, 2

PARAMS = {
    **COMMON,
    "h_over_dx": Param(1.5, "", "smoothing length / particle spacing (support 4.5 dx with the quintic spline)",
                       low=0.8, high=3.0),
    "n_x": Param(24, "", "particles along x (and z in 3D)", low=4, high=4096),
    "n_y": Param(48, "", "particles along y, across the interfaces", low=8, high=4096),
    "dx": Param(1e-5, "m", "particle spacing", low=0.0, low_open=True),
    "rho0": Param(1e3, "kg/m^3", "density of fluid a", low=0.0, low_open=True),
    "density_ratio": Param(1.0, "", "density of fluid b / density of fluid a", low=1e-3, high=1e3),
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity of fluid a", low=0.0, low_open=True),
    "viscosity_ratio": Param(1.0, "", "kinematic viscosity of fluid b / that of fluid a", low=0.0, low_open=True,
                             high=1e4),
    "sigma": Param(1e-5, "N/m (3D), N (2D)", "surface tension of the a-b interface (its capillary speed is the "
                   "scene's velocity scale, which sets the sound speed)", low=0.0, low_open=True),
    "theta0": Param(90.0, "degrees", "static contact angle (in fluid a) on the solid", low=0.0, low_open=True,
                    high=179.999),
    "shape": Param("gaussian", "", "pairwise-force shape function (gaussian: the shape of every two-phase study; "
                   "cosine: the slab's other)", choices=("gaussian", "cosine")),
    "h_int_over_dx": Param(4.5, "", "pairwise-force cut-off / particle spacing (the lattice sums of the "
                           "pairwise energy match the seed's integrals to 1% at 4.5, 21% low at 3)", low=1.0, high=9.0),
    "kT": Param(0.0, "J", "thermal energy of the random stress, on every pair the viscosity acts on, a-b pairs "
                "among them (0: none; its thermal speed (kB T / m)^(1/2) must stay below the capillary speed)",
                low=0.0),
    "seed": Param(0, "", "seed of the random stress", low=0),
    "t_out": output_times(tuple(round(k * 1e-3, 6) for k in range(1, 13))),  # 870 steps
}
THERMAL_LAYERS = 4  # layers one spacing thick on each side of an interface with a temperature of their own
THERMAL_BOUND = 0.03  # m <v_a^2> / kB T within 3% in every layer and the bulk (issue 44)


def two_fluids(p: dict, *, walls: bool = False) -> Model:
    """Fluids a and b (and a solid phase) with pairwise forces from sigma and theta0; the equation of
    state's background pressure cancels the pairwise force's bulk pressure, so the initial lattice
    starts near equilibrium; the random stress where the scenario has kT > 0."""
    dim, dx = p["dim"], p["dx"]
    n = 1.0 / dx**dim
    h_int = p["h_int_over_dx"] * dx
    forces = pairwise_strengths(sigma=p["sigma"], theta0_deg=p["theta0"], n=n, n_solid=n, h_int=h_int, dim=dim,
                                shape=p["shape"])
    tension = p["sigma"] > 0  # without it (Rayleigh-Taylor without tension) no pairwise force
    # the capillary velocity sqrt(|p_int| / rho) of the lighter fluid bounds the flow speed, or the
    # gravity wave speed sqrt(g H) across the walls; Mach from the common parameter. A particle's own
    # speed reaches 5 thermal speeds (kB T / m)^(1/2) (in 1e9 particle-steps, beyond the 4 of a small
    # run: the capillary-wave ensembles), which the neighbour lists' schedule must cover
    rho_b = p["rho0"] * p["density_ratio"]
    gravity = p.get("gravity", 0.0)
    flow = max(math.sqrt(abs(forces.bulk_pressure) / min(p["rho0"], rho_b)), math.sqrt(gravity * p["n_y"] * dx))
    thermal = math.sqrt(p["kT"] / (min(p["rho0"], rho_b) * dx ** dim))
    if thermal >= flow:
        raise ParameterError(f"parameter 'kT' = {p['kT']:g} J is not allowed: its thermal speed (kB T / m)^(1/2) = "
                             f"{thermal:.3g} m/s reaches the capillary speed {flow:.3g} m/s (the interfaces would not "
                             f"hold); allowed: kT < {flow ** 2 * min(p['rho0'], rho_b) * dx ** dim:.3g} J")
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"],
                  sound_speed=flow / p["mach"], v_max=max(flow, 5 * thermal),
                  phases=(Phase("a"), Phase("b", rho0=rho_b, nu=p["viscosity_ratio"] * p["nu"]),
                          Phase("solid", solid=True)), seed=p["seed"])
    terms = fluid_terms(p, nu=p["nu"], p_background=-forces.bulk_pressure)
    if tension:
        terms.append(Pairwise(shape=p["shape"], strength=tuple(map(tuple, forces.s)), h_int=h_int, sigma=p["sigma"]))
    if p["kT"] > 0:
        terms.append(RandomStress(kT=p["kT"]))
    if walls:
        terms.append(Walls(bodies=walls_of(p["n_y"] * dx, p["slip_length"])))
    if gravity > 0:
        terms.append(BodyForce(g=(0.0, -gravity, 0.0)))
    return Model(fluid=fluid, terms=terms)


def pair_energy(p: dict) -> float:
    """n_eq eps [J]: the number density 1 / dx^d times eps, the magnitude of the integral of a like
    pair's potential (warpsph.pairwise_parameters; kB T / (n_eq eps) = v_T^2 / (2 v_c^2))."""
    dim, dx = p["dim"], p["dx"]
    n = 1.0 / dx**dim
    forces = pairwise_strengths(sigma=p["sigma"], theta0_deg=p["theta0"], n=n, n_solid=n, h_int=p["h_int_over_dx"] * dx,
                                dim=dim, shape=p["shape"])
    return n * forces.eps


def slab_setup(p: dict) -> Setup:
    dim, dx = p["dim"], p["dx"]
    counts = [p["n_x"], p["n_y"]] + ([p["n_x"]] if dim == 3 else [])
    x = lattice(counts, dx, (0.0, 0.0, 0.0))
    side_y = p["n_y"] * dx
    phase = np.where(np.abs(x[:, 1] - side_y / 2) < side_y / 4, FLUID_A, FLUID_B)
    side_x = p["n_x"] * dx
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(side_x, side_y, side_x if dim == 3 else 0.0),
                    periodic=(True, True, dim == 3))
    return Setup(particles={"x": x, "phase": phase}, model=two_fluids(p), domain=domain, t_out=p["t_out"], dt=p["dt"])


def frame_stresses(setup: Setup, frames, indices) -> list:
    """Solver.stress_parts (kinetic stress, virial [J], pair force [N]; per particle, in id order) at
    each stored frame of ``indices``: the frame's positions, velocities and number densities (which
    a density summation recomputes) on a solver of the run's set-up, calibrated on its initial
    lattice as the run was, on the run's device; the density and pressure follow from them, as in
    the run's step."""
    solver = start(setup, str(frames["parameters"].attrs["device"]))
    s, dim = solver.state, setup.model.fluid.dim
    g = frames["particles/all"]
    out = []
    for k in indices:
        pid = s.pid.numpy()
        for name, stored in (("x", "position"), ("v", "velocity")):
            host = np.zeros((s.count, 3), dtype=np.float32)
            host[:, :dim] = g[f"{stored}/value"][k][pid]
            getattr(s, name).assign(host)
        s.n.assign(g["number_density/value"][k][pid].astype(np.float32))
        solver.build_neighbours(sort=False)
        solver.derive_state()
        parts = [np.empty((s.count, dim)) for _ in range(3)]
        for kept, part in zip(parts, solver.stress_parts()):
            kept[pid] = part
        out.append(tuple(parts))
    return out


def second_half(times) -> np.ndarray:
    """Indices of the stored frames at t >= t_end / 2 (t > 0): the settled part of a run."""
    return np.nonzero((times >= times[-1] / 2) & (times > 0))[0]


def slab_analyse(p, frames) -> dict:
    """At each stored time of the second half of the run: the Kirkwood-Buff surface tension over the
    prescribed sigma (P = the sum of the particle stresses / box volume, P_N = P_yy, P_T the mean of
    the other components) and the normal pressure P_N(y) in layers one spacing thick
    (warpsph.measure.normal_pressure_profile); their means over those times with the standard
    errors of block means."""
    times = frames["particles/all/position/time"][:]
    later = second_half(times)
    dim, side_y, side_x = p["dim"], p["n_y"] * p["dx"], p["n_x"] * p["dx"]
    area = side_x ** (dim - 1)
    ratios, profiles = [], []
    for k, (kinetic, virial, force) in zip(later, frame_stresses(slab_setup(p), frames, later)):
        pressure = (kinetic + virial).sum(axis=0) / (area * side_y)
        # Kirkwood-Buff, two interfaces: sigma = (L_y / 2) <P_N - P_T>
        ratios.append(0.5 * side_y * (pressure[1] - np.delete(pressure, 1).mean()) / p["sigma"])
        y = np.mod(frames["particles/all/position/value"][k][:, 1].astype(np.float64), side_y)
        profiles.append(normal_pressure_profile(y, kinetic[:, 1] + virial[:, 1], virial[:, 1], force[:, 1], side_y,
                                                area, p["n_y"]))
    blocks = min(10, len(later))
    sigma, sigma_error = block_mean(np.array(ratios), blocks)
    profile, profile_error = block_mean(np.array(profiles), blocks)
    out = {"time": times[later], "sigma_over_prescribed": np.array(ratios), "mean_sigma_over_prescribed": float(sigma),
           "sigma_error": float(sigma_error), "normal_pressure": profile, "normal_pressure_error": profile_error,
           "kT_over_n_eps": p["kT"] / pair_energy(p)}
    if p["kT"] > 0:
        out.update(interface_temperatures(p, frames, later))
    return out


def interface_temperatures(p, frames, indices) -> dict:
    """m <v_a^2> / kB T (per component, block means with their standard errors over the frames of
    ``indices``) in layers k dx <= distance to the nearer interface < (k + 1) dx, k < THERMAL_LAYERS,
    on the side of fluid a and of fluid b, and in the bulk beyond; the interfaces at y = L_y / 4 and
    3 L_y / 4, where the slab starts."""
    g = frames["particles/all"]
    dx, side_y = p["dx"], p["n_y"] * p["dx"]
    y = g["position/value"][indices][..., 1]
    distance = np.minimum(np.abs(y - side_y / 4), np.abs(y - 3 * side_y / 4))
    inside = g["species/value"][indices[0]] == FLUID_A
    v, mass = g["velocity/value"][indices], g["mass"][:]
    edges = np.arange(THERMAL_LAYERS + 1) * dx
    out = {}
    for name, mine in (("a", inside), ("b", ~inside)):
        series = layer_temperatures(np.where(mine[None], distance, np.nan), v, mass, p["kT"], p["dim"], edges)
        out[f"{name}_temperature"], out[f"{name}_error"] = block_mean(series)
    bulk = layer_temperatures(distance, v, mass, p["kT"], p["dim"], [THERMAL_LAYERS * dx, side_y])
    out["bulk_temperature"], out["bulk_error"] = block_mean(bulk)
    return out


SLAB_BOUNDS = {"gaussian": 0.05, "cosine": 0.15}  # docs/multiphase.md, the slab-shapes row: 5% (15%)
FLAT_BOUND = 3.0  # standard errors: P_N(y) uniform across the interfaces (issue 44)


def slab_check(p, results):
    """sigma_KB against the prescribed sigma, the slab-shapes study's bound for the shape; with kT > 0,
    the normal pressure P_N(y) flat within 3 standard errors and the temperature in every layer
    beside the interfaces and in the bulk."""
    checks = [Check(f"|sigma_KB / sigma - 1|, sigma_KB the Kirkwood-Buff integral (L_y / 2) <P_N - P_T> over "
                    f"t = {results['time'][0]:g} ... {results['time'][-1]:g} s ({p['shape']} shape)",
                    abs(results["mean_sigma_over_prescribed"] - 1), SLAB_BOUNDS[p["shape"]],
                    f"the prescribed sigma = {p['sigma']:g} {'N' if p['dim'] == 2 else 'N/m'}")]
    if p["kT"] > 0:  # at kB T = 0 the scatter of the frames is what remains of the start's transient, no error scale
        profile, error = np.asarray(results["normal_pressure"]), np.asarray(results["normal_pressure_error"])
        checks.append(Check(f"largest |P_N(y) - <P_N>_y| / its standard error over the {len(profile)} layers across "
                            f"the slab (P_N Irving-Kirkwood's, kinetic part included; errors of block means over the "
                            f"times of sigma_KB)", float(np.max(np.abs(profile - profile.mean()) / error)), FLAT_BOUND,
                            "mechanical equilibrium: the normal pressure uniform across flat interfaces"))
    if p["kT"] > 0:
        keys = ("a_temperature", "b_temperature", "bulk_temperature")
        t = np.concatenate([np.ravel(results[k]) for k in keys])
        error = max(float(np.max(results[k.replace("temperature", "error")])) for k in keys)
        checks.append(Check(f"largest |m <v_a^2> / kB T - 1| of the first {THERMAL_LAYERS} layers on each side of the "
                            f"interfaces and of the bulk, each component (standard errors up to {error:.2g})",
                            float(np.max(np.abs(t - 1))), THERMAL_BOUND, "equipartition, m <v_a^2> = kB T"))
    return checks


def between_walls(p: dict, model: Model, fluid_phase) -> Setup:
    """Fluid between two solid half-spaces, y < 0 and y > H = n_y dx (each filled ceil(r_c / dx)
    layers deep), periodic along x (and z); ``fluid_phase(x)`` gives the phase of each fluid
    lattice point x."""
    dim, dx = p["dim"], p["dx"]
    layers = math.ceil(model.fluid.support / dx)
    height, side = p["n_y"] * dx, p["n_x"] * dx
    domain = Domain(lo=(0.0, -layers * dx, 0.0), hi=(side, height + layers * dx, side if dim == 3 else 0.0),
                    periodic=(True, False, dim == 3))
    particles, filling = solid_and_fluid(walls_of(height, p["slip_length"]), domain, model.fluid, solid_phase=SOLID,
                                         fluid_phase=fluid_phase)
    return Setup(particles=particles, model=model, domain=domain, t_out=p["t_out"], dt=p["dt"],
                 porosity=(filling.porosity, filling.geometric_porosity))


def walls_of(height: float, slip: float) -> tuple:
    """The bottom (y < 0) and top (y > height) walls as bodies, of slip length ``slip`` [m]."""
    return (Body("bottom", HalfSpace((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), slip=slip),
            Body("top", HalfSpace((0.0, height, 0.0), (0.0, -1.0, 0.0)), slip=slip))


def wall_drop_setup(p: dict) -> Setup:
    """Fluid a starts as a block on the bottom wall with the area of a half-disk of radius R =
    drop_radius (in 3D the volume of a half-ball): half-width w k and height w / k (2D; in 3D
    half-width w k^(1/2)), w = R sqrt(pi) / 2, k = 1 (``block``), 2 (``film``) or 1/2 (``column``).
    The contact line on a particle wall pins (hysteresis): a drop spreading to theta0 stops above
    it, one receding stops below, so the static angle is bracketed from both sides (film and block
    below theta0 = 90, block and column above). Thermal fluctuations (``kT`` > 0, the random
    stress) free the pinned line: the drop then settles to one angle from either start."""
    dim, dx = p["dim"], p["dx"]
    # (2w)^(d-1) w = the area of a half-disk (2D) or the volume of a half-ball (3D) of radius R
    w = p["drop_radius"] * (math.sqrt(math.pi) / 2 if dim == 2 else (math.pi / 6) ** (1 / 3))
    k = START_ASPECT[p["start"]] ** (1 / (dim - 1))
    lateral = [0, 2][:dim - 1]

    def block(x):
        inside = np.all(np.abs(x[:, lateral] - p["n_x"] * dx / 2) < w * k, axis=1) & (x[:, 1] < w / k ** (dim - 1))
        return np.where(inside, FLUID_A, FLUID_B)

    return between_walls(p, two_fluids(p, walls=True), block)


def wall_drop_analyse(p, frames) -> dict:
    """The contact angle [degrees] at each stored time after the start (warpsph.measure.contact_angle:
    a circle fit to the a-b interface above the layer h_int next to the bottom wall, cut with the
    wall; NaN where no interface is left to fit) and its mean over the last fifth of those times."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    later = np.nonzero(times > 0)[0]
    dx, side = p["dx"], p["n_x"] * p["dx"]
    angles = []
    for k in later:
        try:
            angles.append(contact_angle(g["position/value"][k], g["species/value"][k], FLUID_A, FLUID_B, dx, 0.0,
                                        p["h_int_over_dx"] * dx, side))
        except ValueError:  # the drop spread flat or left the wall
            angles.append(math.nan)
    angles = np.array(angles)
    return {"time": times[later], "theta": angles, "settled_theta": float(angles[-max(len(angles) // 5, 1):].mean())}


CONTACT_ANGLE_BOUND = 5.0  # degrees; docs/multiphase.md, the thermal contact-angle rows


def wall_drop_check(p, results):
    """The settled angle against Young's law's theta0 (a pinned contact line, kT = 0, stops short)."""
    t = results["time"]
    first = t[-max(len(t) // 5, 1)]
    return [Check(f"|theta - theta0| [degrees], theta the contact angle's mean over t = {first:g} ... {t[-1]:g} s",
                  abs(results["settled_theta"] - p["theta0"]), CONTACT_ANGLE_BOUND,
                  f"Young's law, the static angle theta0 = {p['theta0']:g} degrees")]


def layers_setup(p: dict) -> Setup:
    """Fluid a fills y < fraction H, fluid b (density_ratio rho_a) the rest, each particle at the
    density of the hydrostatic pressure P(y) = g int_y^H rho dy' (the equation of state inverted):
    the layers start at rest in equilibrium."""
    height, interface = p["n_y"] * p["dx"], p["fraction"] * p["n_y"] * p["dx"]
    rho_a, rho_b, g = p["rho0"], p["rho0"] * p["density_ratio"], p["gravity"]
    s = between_walls(p, two_fluids(p, walls=True), lambda x: np.where(x[:, 1] < interface, FLUID_A, FLUID_B))
    y, phase = s.particles["x"][:, 1], s.particles["phase"]
    pressure = g * np.where(y < interface, rho_b * (height - interface) + rho_a * (interface - y), rho_b * (height - y))
    rho0 = s.model.fluid.densities()[phase]
    s.density = np.where(phase == SOLID, rho0, s.model.term("pressure").density(pressure, rho0, s.model))
    return s


def layers_analyse(p, frames) -> dict:
    """dP/dy / (-rho g) in each layer at each stored time after the start: a least-squares line
    through the fluid particles' pressures more than h_int + r_c from the interface and the walls,
    rho their mean density (a few per mil above rho0_k, compressed by the weight above them).
    The layers start in equilibrium but not in the discrete one near the walls and the interface,
    so they ring a little: the mean over the frames is the hydrostatic gradient."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    dx, height = p["dx"], p["n_y"] * p["dx"]
    margin = (p["h_int_over_dx"] + 3 * p["h_over_dx"]) * dx
    interface = p["fraction"] * height
    ratios = []
    for k in np.nonzero(times > 0)[0]:
        x, pressure, phase = g["position/value"][k], g["pressure/value"][k], g["species/value"][k]
        density = g["density/value"][k]
        row = []
        for phase_k, (lo, hi) in enumerate(((0.0, interface), (interface, height))):
            keep = (phase == phase_k) & (x[:, 1] > lo + margin) & (x[:, 1] < hi - margin)
            row.append(np.polyfit(x[keep, 1], pressure[keep], 1)[0] / (-density[keep].mean() * p["gravity"]))
        ratios.append(row)
    ratios = np.array(ratios)
    return {"time": times[times > 0], "gradient_over_rho_g": ratios, "mean_gradient_over_rho_g": ratios.mean(axis=0)}


HYDROSTATIC_BOUND = 0.01  # 1% at every output once the layers' ringing has died out (tests/test_defaults.py;
# the default gave 0.9994 ... 1.0002 / 1.0034 at 4, 5 and 6 ms, the cosine shape 1.0003 / 0.9991 ... 1.002); a
# body force missing from the walls' pressure, or the wrong density in it, is off by 10% or more


def layers_check(p, results):
    """Each layer's gradient at every stored time against hydrostatics."""
    t = ", ".join(f"{x:g}" for x in results["time"])
    return [Check(f"largest |dP/dy / (-rho g) - 1| in layer {name} at t = {t} s",
                  float(np.max(np.abs(results["gradient_over_rho_g"][:, k] - 1))), HYDROSTATIC_BOUND,
                  f"hydrostatics, dP/dy = -rho_{name} g")
            for k, name in enumerate("ab")]


def drop_setup(p: dict) -> Setup:
    """A square (cube) of fluid a of the area (volume) of the disk (ball) of radius R = drop_radius
    in the middle of a square (cubic) box, in fluid b."""
    side = p["n_x"] * p["dx"]
    if p["n_y"] != p["n_x"]:
        raise ParameterError(f"parameter 'n_y' = {p['n_y']} is not allowed: the drop's box is square (cubic); "
                             f"allowed: n_y = n_x = {p['n_x']}")
    if not 2 * (p["drop_radius"] + p["h_int_over_dx"] * p["dx"]) < side:
        raise ParameterError(f"parameter 'drop_radius' = {p['drop_radius']:g} m is not allowed: the drop and its "
                             f"interface, 2 (R + h_int), must fit in the box of side {side:g} m; allowed: "
                             f"drop_radius < {side / 2 - p['h_int_over_dx'] * p['dx']:g} m")
    s = slab_setup(p)
    x = s.particles["x"]
    centre = np.array([p["n_x"], p["n_y"], p["n_x"]])[:p["dim"]] * p["dx"] / 2
    inside = np.all(np.abs(x[:, :p["dim"]] - centre) < p["drop_radius"] * math.sqrt(math.pi) / 2, axis=1)
    s.particles["phase"] = np.where(inside, FLUID_A, FLUID_B)  # the square has the area of the circle
    return s


def drop_analyse(p, frames) -> dict:
    """The Laplace jump dp [Pa] and equivalent radius R [m] (warpsph.measure.laplace_jump, the band
    h_int + 2 dx around the interface left out) at each stored time of the second half of the run,
    dp R / ((d - 1) sigma), and its mean with the standard error of 10 block means (the jump rings
    with the box's sound waves)."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    later = second_half(times)
    dim, dx = p["dim"], p["dx"]
    ratios = []
    for k, (kinetic, virial, _) in zip(later, frame_stresses(drop_setup(p), frames, later)):
        dp, radius = laplace_jump(g["position/value"][k], g["species/value"][k], g["number_density/value"][k],
                                  kinetic + virial, dim, dx, (p["h_int_over_dx"] + 2) * dx, p["n_x"] * dx)
        ratios.append(dp * radius / ((dim - 1) * p["sigma"]))  # Young-Laplace: dp = (d - 1) sigma / R
    ratios = np.array(ratios)
    mean, error = block_mean(ratios, blocks=min(10, len(ratios))) if len(ratios) > 1 else (ratios.mean(), math.nan)
    return {"time": times[later], "laplace_ratio": ratios, "mean_laplace_ratio": float(mean),
            "laplace_error": float(error)}


YOUNG_LAPLACE_BOUND = 0.05  # docs/multiphase.md, the young-laplace row: 5%


def drop_check(p, results):
    """The mean jump against Young-Laplace: within the young-laplace study's 5% plus three standard
    errors of the mean (the jump rings with the box's sound waves until long after the default's
    end: docs/multiphase.md, drops at rest)."""
    t, error = results["time"], results["laplace_error"]
    bound = YOUNG_LAPLACE_BOUND + (3 * error if math.isfinite(error) else 0.0)
    return [Check(f"|dp R / ((d - 1) sigma) - 1|, dp the drop's Laplace jump, mean over t = {t[0]:g} ... {t[-1]:g} s "
                  f"(bound: 5% + 3 standard errors of {error:.3g})", abs(results["mean_laplace_ratio"] - 1), bound,
                  "Young-Laplace, dp = sigma / R (2D), 2 sigma / R (3D)")]


START_ASPECT = {"film": 2.0, "block": 1.0, "column": 0.5}  # half-width / w of the starting block of fluid a
WALLS = {**PARAMS, "n_y": Param(32, "", "fluid particles between the walls", low=8, high=4096),
         "gravity": Param(0.0, "m/s^2", "gravity along -y", low=0.0),
         "slip_length": Param(0.0, "m", "Navier slip length of both walls (0: no slip, inf: free slip)", low=0.0,
                              infinite=True)}
WALL_DROP_PARAMS = {**WALLS, "start": Param("block", "", "starting shape of the drop", choices=tuple(START_ASPECT)),
                    "theta0": Param(60.0, "degrees", "static contact angle (in fluid a) on the solid", low=0.0,
                                    low_open=True, high=179.999),
                    "n_x": Param(72, "", "particles along x (and z in 3D)", low=4, high=4096),
                    "n_y": Param(28, "", "fluid particles between the walls", low=8, high=4096),
                    "drop_radius": Param(1.2e-4, "m", "radius of the half-disk (half-ball) of the drop's area (volume)",
                                         low=0.0, low_open=True),
                    "nu": Param(1e-7, "m^2/s", "kinematic viscosity (Ohnesorge number ~0.1: docs/multiphase.md, "
                                "drops at rest)", low=0.0, low_open=True),
                    "kT": Param(6.13e-13, "J", "thermal energy of the random stress (0: none); the default, a thermal "
                                "speed (kB T / m)^(1/2) of 0.1 the capillary speed at the default sigma and dx, frees "
                                "the contact line, which pins without it", low=0.0),
                    "seed": Param(1, "", "seed of the random stress", low=0),
                    "t_out": output_times(tuple(round(k * 2.75e-3, 7) for k in range(1, 21)))}  # 4000 steps
LAYERS_PARAMS = {**WALLS, "n_x": Param(12, "", "particles along x (and z in 3D)", low=4, high=4096),
                 "n_y": Param(80, "", "fluid particles between the walls", low=8, high=4096),
                 "fraction": Param(0.5, "", "height of the layer of fluid a / the gap", low=0.0, low_open=True, high=1.0),
                 "density_ratio": Param(0.5, "", "density of fluid b (above) / density of fluid a (below)", low=1e-3,
                                        high=1e3),
                 "gravity": Param(10.0, "m/s^2", "gravity along -y", low=0.0, low_open=True),
                 # at 3e-5 m^2/s the viscous limit sets dt at 3x the acoustic one, and the layers' ringing
                 # (they start in the continuum equilibrium, not the discrete one) dies out in 3 ms
                 "nu": Param(3e-5, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
                 "t_out": output_times((0.004, 0.005, 0.006))}
DROP_PARAMS = {**PARAMS, "n_x": Param(60, "", "particles along x and y (and z in 3D): a square (cubic) box", low=4,
                                       high=4096),
               "n_y": Param(60, "", "particles along y (= n_x)", low=8, high=4096),
               "drop_radius": Param(1e-4, "m", "radius of the drop once round", low=0.0, low_open=True),
               "nu": Param(1e-7, "m^2/s", "kinematic viscosity (Ohnesorge number ~0.1: docs/multiphase.md, drops at "
                           "rest)", low=0.0, low_open=True),
               # 4070 steps; outputs every 25 steps over the second half, where the jump is measured
               "t_out": output_times(tuple(round(0.028 + k * 3.5e-4, 7) for k in range(81)))}
SLAB = Scenario("slab", "periodic slab of fluid a in fluid b: two flat PF-SPH interfaces", PARAMS, slab_setup,
                slab_analyse, slab_check)
DROP = Scenario("drop", "a square of fluid a relaxing to a circular (2D) or spherical drop in fluid b", DROP_PARAMS,
                drop_setup, drop_analyse, drop_check)
WALL_DROP = Scenario("wall_drop", "a block of fluid a on a solid wall settling to the static contact angle theta0",
                     WALL_DROP_PARAMS, wall_drop_setup, wall_drop_analyse, wall_drop_check)
LAYERS = Scenario("layers", "fluid a below fluid b between walls, under gravity: hydrostatic in each layer",
                  LAYERS_PARAMS, layers_setup, layers_analyse, layers_check)
