"""Stokes flow through periodic porous media, driven by a body force F along x (Morris, Fox and Zhu
1997, section 5).

``cylinder_array``: the square array of cylinders, one per periodic cell of side L (2D), against
Sangani and Acrivos (1982); ``sphere_array``: the simple cubic array of spheres (3D) against Zick
and Homsy (1982); ``disc_pack``: a random pack of polydisperse discs. The solids are built from
signed distance functions, or (``route = "image"``) from a binary image of the same solids.

Everything may move with an extra uniform velocity V along y (``speed``): the bodies as moving
bodies and the fluid from its start, under the same force (Galilean invariance).

Results: the superficial velocity U = sum_fluid V_i u_i / L^d (V_i = 1/n_i) at each frame, its
change over the last tenth of the run (steady below 1e-3), the permeability k = nu U / F, the
drag on the bodies (their force along x) over rho F V_fluid (V_fluid = phi L^d, the geometric
pore volume), and for the arrays the dimensionless drag K against its reference:
K = F L^2 / (nu U) (cylinders), K = F L^3 / (6 pi nu a U) (spheres). The references define the
force on a body in the flow driven by a mean pressure gradient G, which is G L^d: a body force F
on the fluid alone drives the same flow at G = rho F, and the force on the body is then
rho F (L^d - V_solid), without the mean gradient's buoyancy G V_solid, so K takes rho F L^d
(warpsph.analytic.square_array_drag). With rho F (L^d - V_solid) instead, K would be (1 - c)
times lower at every c (the cylinder-array study, 20 particles per diameter, c = 0.05, 0.1257 and
0.2: 15.60, 30.46 and 51.84 against the tables' 15.56, 30.30 and 51.53 with L^2; 14.82, 26.63 and
41.47 with L^2 - pi a^2).

Each default is a validated setting (docs/solids-and-slip.md) and its check takes that study's
bound: ``cylinder_array`` the cylinder-array study's 20 per diameter at Mach 0.05 to t = 6000 s,
K within 2% of Sangani and Acrivos (with kB T, the layers around the cylinder within 3% of kB T);
``disc_pack`` the disc-pack study's 10 per radius, to t = 2.1 s (U 0.07% above its value at the
study's 3 s: ``--set t_end=3`` runs the study's), k within 1% of the study's (``--set
force=7.5e-9 --set mach=0.2121`` is its Darcy check, the same fluid driven half as hard);
``sphere_array`` a reduced array, 12 per diameter to t = 4000 s (a minute on one CPU core; the
sphere-array study's 16 and 20 per diameter to 5000 s take 6 and 19 minutes there: ``--set n_diameter=16 --set t_end=5000``), K within 3% of Zick and Homsy: this
default measured 4.311 (+0.45%; 4.304 to 5000 s, 4.370 at 10 per diameter; the study's 4.278 and
4.258 at 16 and 20).
"""

import math

import numpy as np

from warpsph.analytic import simple_cubic_drag, square_array_drag
from warpsph.domain import Domain
from warpsph.geometry import Ball, Body, Grains, lattice, solid_from_image
from warpsph.kernels.smoothing import get_kernel
from warpsph.measure import block_mean, layer_temperatures
from warpsph.model import Fluid, Model, Phase
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.terms.body_force import BodyForce
from warpsph.terms.common import COMMON, fluid_terms
from warpsph.terms.random_stress import RandomStress
from warpsph.terms.transport_velocity import TransportVelocity
from warpsph.terms.walls import Walls

FLUID, SOLID = 0, 1

FLOW = {
    **{k: v for k, v in COMMON.items() if k != "dim"},
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
    "force": Param(1.5e-8, "m/s^2", "body force along x", low=0.0),
    "speed": Param(0.0, "m/s", "uniform velocity along y of the bodies and of the fluid at the start"),
    "slip_length": Param(0.0, "m", "Navier slip length of the solids (0: no slip, inf: free slip)", low=0.0,
                         infinite=True),
    "kT": Param(0.0, "J", "thermal energy of the random stress (0: none)", low=0.0),
    "seed": Param(0, "", "seed of the random stress", low=0),
    "mach": Param(0.1, "", "velocity scale / sound speed; the velocity scale is the larger of the expected "
                  "largest speed and sqrt(F L), so that the density varies by ~mach^2", low=0.0, low_open=True,
                  high=0.3),
    "transport": Param(1.0, "", "background pressure of the transport velocity / (rho0 c^2) (Adami et al. 2013); "
                       "0: particles drift with v", low=0.0),
    "route": Param("analytic", "", "solids from their signed distance functions, or from a binary image of them",
                   choices=("analytic", "image")),
    "pixels_per_dx": Param(4, "", "pixels per particle spacing of the image route", low=4, high=64),
    "t_end": Param(2000.0, "s", "simulated time", low=0.0, low_open=True),
    "frames": Param(20, "", "frames, evenly spaced in time (a multiple of 10: the steady-state check compares "
                    "the last with the one at 0.9 t_end)", low=10, high=100000),
}
ARRAY = {**FLOW, "cell": Param(0.1, "m", "side L of the periodic cell", low=0.0, low_open=True),
         "n_diameter": Param(20, "", "particles per diameter (L / dx is rounded to a whole number)", low=4, high=1024)}
CYLINDERS = {**ARRAY, "radius": Param(0.02, "m", "cylinder radius a", low=0.0, low_open=True),
             "mach": Param(0.05, "", "velocity scale / sound speed, as the porous flows' (0.05, the cylinder-array "
                           "study's: at 0.1 U still drifts by a few 1e-3 over the last tenth)", low=0.0, low_open=True,
                           high=0.3),
             "t_end": Param(6000.0, "s", "simulated time (U steady to 1e-3 over the last tenth)", low=0.0,
                            low_open=True)}
SPHERES = {**ARRAY, "radius": Param(0.031018, "m", "sphere radius a (0.031018 L: solid fraction 0.125)", low=0.0,
                                    low_open=True),
           "force": Param(1.5e-8, "m/s^2", "body force along x", low=0.0, low_open=True),
           "n_diameter": Param(12, "", "particles per diameter (L / dx is rounded to a whole number)", low=4, high=1024),
           "t_end": Param(4000.0, "s", "simulated time", low=0.0, low_open=True)}
PACK = {**FLOW, "mach": Param(0.3, "", "velocity scale sqrt(F L) / sound speed (0.3: at U ~ 1e-9 m/s the pressure "
                              "forces of the particles' own relaxation, ~c^2, are comparable to the drive; at 0.1 "
                              "they move k by per cents over the run)", low=0.0, low_open=True, high=0.3),
        "n_discs": Param(50, "", "discs in the periodic cell", low=1, high=100000),
        "solid_fraction": Param(0.5, "", "area of the discs / area of the cell", low=0.0, low_open=True, high=0.6),
        "radius": Param(1e-3, "m", "mean disc radius R", low=0.0, low_open=True),
        "spread": Param(0.5, "", "radii uniform in [1 - spread, 1 + spread] R", low=0.0, high=0.9),
        "gap": Param(0.3, "", "narrowest gap between two discs / R (the pack's narrowest throat)", low=0.0,
                     low_open=True),
        "n_radius": Param(10, "", "particles per mean radius R", low=2, high=1024),
        "pack_seed": Param(1, "", "seed of the random sequential addition", low=0),
        "t_end": Param(2.1, "s", "simulated time (U is 0.07% above its value at 3 s, the disc-pack study's end)",
                       low=0.0, low_open=True)}


def periodic_medium(p: dict, *, dim: int, length: float, dx: float, shapes: dict, v_max: float,
                    solid_volume: float) -> Setup:
    """A periodic cube (square) of side ``length`` [m] with the solids ``shapes`` (name -> Shape),
    each a body moving at ``speed`` along y, the fluid starting with that velocity, driven by F."""
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(length, length, length if dim == 3 else 0.0), periodic=(True, True, dim == 3))
    v_max = max(v_max, 4 * math.sqrt(p["kT"] / (p["rho0"] * dx ** dim)))  # the flow's or the thermal speed
    sound = max(v_max, math.sqrt(p["force"] * length)) / p["mach"]
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"], sound_speed=sound,
                  v_max=v_max + abs(p["speed"]), phases=(Phase("fluid"), Phase("solid", solid=True)), seed=p["seed"])
    if p["route"] == "image":
        shapes = {name: solid_from_image(raster(shape, domain, dx / p["pixels_per_dx"], dim), domain, dx, dim)
                  for name, shape in shapes.items()}
    velocity = (0.0, p["speed"], 0.0)
    bodies = tuple(Body(name, shape, velocity=velocity, slip=p["slip_length"]) for name, shape in shapes.items())
    particles, filling = solid_and_fluid(bodies, domain, fluid, solid_phase=SOLID)
    particles["v"][filling.fluid] = velocity
    terms = fluid_terms(p, nu=p["nu"]) + [Walls(bodies=bodies)]
    terms += [TransportVelocity(p_background=p["transport"] * p["rho0"] * sound ** 2)] if p["transport"] > 0 else []
    terms += [BodyForce(g=(p["force"], 0.0, 0.0))] if p["force"] > 0 else []
    terms += [RandomStress(kT=p["kT"])] if p["kT"] > 0 else []
    t_out = np.linspace(0.0, p["t_end"], p["frames"] + 1)[1:]
    return Setup(particles=particles, model=Model(fluid=fluid, terms=terms), domain=domain, t_out=tuple(t_out),
                 dt=p["dt"], porosity=(filling.porosity, 1.0 - solid_volume / length ** dim))


def raster(shape, domain: Domain, pixel: float, dim: int) -> np.ndarray:
    """A binary image of ``shape`` over ``domain`` at pixel size ``pixel`` [m] (True: solid),
    indexed x first."""
    counts = np.round((np.asarray(domain.hi) - np.asarray(domain.lo))[:dim] / pixel).astype(int)
    centres = lattice(counts, pixel, domain.lo)
    return (shape.distance(centres) <= 0).reshape(tuple(counts))


def lane_speed(p: dict, width: float) -> float:
    """F w^2 / (8 nu) [m/s]: the centre speed of plane Poiseuille flow in a lane of ``width`` w [m],
    a bound on the flow's largest speed for w the cell side (the list schedule's v_max)."""
    return p["force"] * width ** 2 / (8 * p["nu"])


def array_cell(p: dict) -> tuple:
    """(L, dx) of an array: L / dx the whole number nearest n_diameter L / (2 a)."""
    n = max(int(round(p["n_diameter"] * p["cell"] / (2 * p["radius"]))), 4)
    return p["cell"], p["cell"] / n


def cylinder_array_setup(p: dict) -> Setup:
    L, dx = array_cell(p)
    a = p["radius"]
    if not 2 * a < L:
        raise ParameterError(f"parameter 'radius' = {a:g} m is not allowed: must be < cell / 2 = {L / 2:g} m")
    return periodic_medium(p, dim=2, length=L, dx=dx, shapes={"cylinder": Ball((L / 2, L / 2, 0.0), a)},
                           v_max=lane_speed(p, L), solid_volume=math.pi * a ** 2)


def sphere_array_setup(p: dict) -> Setup:
    L, dx = array_cell(p)
    a = p["radius"]
    if not 2 * a < L:
        raise ParameterError(f"parameter 'radius' = {a:g} m is not allowed: must be < cell / 2 = {L / 2:g} m")
    return periodic_medium(p, dim=3, length=L, dx=dx, shapes={"sphere": Ball((L / 2, L / 2, L / 2), a)},
                           v_max=lane_speed(p, L), solid_volume=4 / 3 * math.pi * a ** 3)


def random_pack(p: dict) -> tuple:
    """(centres (N, 3) [m], radii (N,) [m], side [m]): random sequential addition of n_discs discs,
    largest first, into a periodic square of side L (a whole number of particle spacings) whose
    solid fraction is about ``solid_fraction``, no two discs closer than gap R."""
    rng = np.random.default_rng(p["pack_seed"])
    R, dx = p["radius"], p["radius"] / p["n_radius"]
    radii = np.sort(rng.uniform(1 - p["spread"], 1 + p["spread"], p["n_discs"]))[::-1] * R
    side = math.ceil(math.sqrt(math.pi * np.sum(radii ** 2) / p["solid_fraction"]) / dx) * dx
    centres = np.zeros((0, 3))
    for k, r in enumerate(radii):
        for _ in range(20000):
            c = np.r_[rng.uniform(0.0, side, 2), 0.0]
            d = c - centres
            d -= np.round(d / side) * side
            d[:, 2] = 0.0
            if np.all(np.linalg.norm(d, axis=1) >= r + radii[:k] + p["gap"] * R):
                centres = np.vstack([centres, c])
                break
        else:
            raise ParameterError(f"disc_pack: disc {k + 1} of {p['n_discs']} found no place at solid fraction "
                                 f"{p['solid_fraction']:g} with gaps of {p['gap']:g} R; allowed: a lower "
                                 "'solid_fraction' or 'gap', or a larger 'spread'")
    return centres, radii, side


def disc_pack_setup(p: dict) -> Setup:
    centres, radii, side = random_pack(p)
    dx = p["radius"] / p["n_radius"]
    support = get_kernel(p["kernel"]).support(p["h_over_dx"] * dx)
    if p["gap"] * p["radius"] < support * (1 - 1e-9):
        raise ParameterError(f"parameter 'gap' = {p['gap']:g} is not allowed: the narrowest throat, gap R = "
                             f"{p['gap'] * p['radius']:g} m, is narrower than the kernel support r_c = {support:g} m; "
                             f"allowed: gap >= {support / p['radius']:.3g} (or more particles per radius)")
    return periodic_medium(p, dim=2, length=side, dx=dx, shapes={"grains": Grains(centres, radii)},
                           v_max=lane_speed(p, 4 * p["radius"]),
                           solid_volume=float(np.sum(math.pi * radii ** 2)))


def flow_through(p: dict, frames, *, length: float, dim: int) -> dict:
    """U(t), its change over the last tenth of the run, its mean and spread (max - min over the
    mean) over the second half, k = nu U / F and the drag on the bodies over rho F V_fluid (see
    the module docstring)."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    volume = length ** dim
    speeds = []
    for k in range(len(times)):
        fluid = g["body/value"][k] < 0
        speeds.append(np.sum(g["velocity/value"][k][fluid, 0] / g["number_density/value"][k][fluid]) / volume)
    speeds = np.array(speeds)
    last = len(times) - 1
    before = int(np.argmin(np.abs(times - 0.9 * times[-1])))
    U = float(speeds[last])
    porosity = float(frames["parameters"].attrs["geometric_porosity"])
    drag = float(np.sum(frames["observables/bodies/force/value"][-1][:, 0]))
    out = {"time": times, "superficial_velocity": speeds, "U": U,
           "U_change_last_tenth": float((speeds[last] - speeds[before]) / speeds[last]) if p["force"] > 0 else float("nan"),
           "U_second_half": float(np.mean(speeds[times >= times[-1] / 2])),
           "U_second_half_spread": float(np.ptp(speeds[times >= times[-1] / 2]) / np.mean(speeds[times >= times[-1] / 2]))
           if p["force"] > 0 else float("nan"),
           "drag_over_rho_F_V": drag / (p["rho0"] * p["force"] * porosity * volume) if p["force"] > 0 else float("nan")}
    out["permeability"] = p["nu"] * U / p["force"] if p["force"] > 0 else float("nan")
    return out


def cylinder_array_analyse(p, frames) -> dict:
    L, dx = array_cell(p)
    out = flow_through(p, frames, length=L, dim=2)
    if p["kT"] > 0:
        out.update(thermal_layers(p, frames, centre=(L / 2, L / 2), length=L, dx=dx))
    c = math.pi * p["radius"] ** 2 / L ** 2
    out["K"] = p["force"] * L ** 2 / (p["nu"] * out["U"]) if p["force"] > 0 else float("nan")
    out["K_reference"] = square_array_drag(c)
    return out


THERMAL_LAYERS = 3  # particle layers around a body with a temperature of their own


def thermal_layers(p, frames, *, centre, length: float, dx: float) -> dict:
    """m <v_a^2> / kB T in the layers k dx <= distance to the cylinder's surface < (k + 1) dx,
    k < 3, and beyond (the bulk), each the mean over the second half of the frames with its block
    standard error (warpsph.measure)."""
    g = frames["particles/all"]
    keep = np.arange(len(g["position/time"])) >= len(g["position/time"]) // 2
    x, v = g["position/value"][keep], g["velocity/value"][keep]
    d = x[..., :2] - np.asarray(centre)
    d -= np.round(d / length) * length
    distance = np.where(g["body/value"][0][None] < 0, np.linalg.norm(d, axis=-1) - p["radius"], np.nan)
    edges = [*(np.arange(THERMAL_LAYERS + 1) * dx), np.inf]
    mean, error = block_mean(layer_temperatures(distance, v, g["mass"][:], p["kT"], 2, edges))
    return {"layer_temperature": mean, "layer_error": error}


SANGANI_ACRIVOS_BOUND = 0.02  # docs/solids-and-slip.md, the cylinder-array row: 2% (0.5% at 20 per diameter)
THERMAL_BOUND = 0.03  # docs/channels.md, the thermal-walls row around the cylinders: 3% of kB T


def drag_check(p, results, bound: float, reference: str) -> Check:
    """K against the reference's drag coefficient."""
    return Check(f"|K / K_ref - 1|, K = {results['K']:.4g} at t = {results['time'][-1]:g} s, "
                 f"{p['n_diameter']} per diameter", abs(results["K"] / results["K_reference"] - 1), bound,
                 f"{reference}, K_ref = {results['K_reference']:.4g}")


def cylinder_array_check(p, results):
    """K against Sangani and Acrivos where a force drives the flow; with kB T, the temperature of
    the layers around the cylinder against equipartition."""
    checks = [drag_check(p, results, SANGANI_ACRIVOS_BOUND, "Sangani and Acrivos (1982)")] if p["force"] > 0 else []
    if p["kT"] > 0:
        worst = float(np.max(np.abs(results["layer_temperature"] - 1)))
        checks.append(Check(f"largest |m <v_a^2> / kB T - 1| of the first {THERMAL_LAYERS} layers around the "
                            "cylinder and beyond, each component", worst, THERMAL_BOUND, "equipartition, m <v_a^2> = kB T"))
    return checks


def sphere_array_analyse(p, frames) -> dict:
    L, _ = array_cell(p)
    out = flow_through(p, frames, length=L, dim=3)
    c = 4 / 3 * math.pi * p["radius"] ** 3 / L ** 3
    out["K"] = p["force"] * L ** 3 / (6 * math.pi * p["nu"] * p["radius"] * out["U"]) if p["force"] > 0 else float("nan")
    out["K_reference"] = simple_cubic_drag(c)
    return out


ZICK_HOMSY_BOUND = 0.03  # docs/solids-and-slip.md, the sphere-array row: 3%


def sphere_array_check(p, results):
    return [drag_check(p, results, ZICK_HOMSY_BOUND, "Zick and Homsy (1982)")]


def disc_pack_analyse(p, frames) -> dict:
    return flow_through(p, frames, length=float(frames["particles/all/box/edges/value"][0][0]), dim=2)


# k [m^2] of the default pack at n_radius = 10 and 14, t_end = 3 s, F = 1.5e-8 m/s^2 (the disc-pack study,
# docs/figures/disc-pack.cpu.json); the parameters free of it: F, nu and rho0
# (Darcy, Stokes flow), the speed (Galilean invariance), the run's length and outputs, and n_radius, the key
STORED_PERMEABILITY = {10: 6.655416958286271e-08, 14: 6.702314999292488e-08}
DARCY_FREE = ("force", "nu", "rho0", "speed", "t_end", "frames", "dt", "n_radius")
DARCY_BOUND = 0.01  # docs/solids-and-slip.md, the disc-pack row: k at F / 2 within 1% of k at F


def disc_pack_check(p, results):
    """The permeability against the disc-pack study's at the same resolution (Darcy: at any force
    F); a pack or resolution the study did not run has no stored value, and no check."""
    stored = STORED_PERMEABILITY.get(p["n_radius"])
    if stored is None or any(p[name] != spec.default for name, spec in PACK.items() if name not in DARCY_FREE):
        return []
    k = results["permeability"]
    return [Check(f"|k / k_study - 1|, k = nu U / F = {k:.4g} m^2 at t = {results['time'][-1]:g} s, {p['n_radius']} "
                  "per radius", abs(k / stored - 1), DARCY_BOUND,
                  f"Darcy: the disc-pack study's k = {stored:.4g} m^2 (F = 1.5e-8 m/s^2, Mach 0.3, t = 3 s)")]


CYLINDER_ARRAY = Scenario("cylinder_array", "Stokes flow through a square array of cylinders (Sangani and Acrivos "
                          "1982)", CYLINDERS, cylinder_array_setup, cylinder_array_analyse, cylinder_array_check)
SPHERE_ARRAY = Scenario("sphere_array", "Stokes flow through a simple cubic array of spheres (Zick and Homsy 1982)",
                        SPHERES, sphere_array_setup, sphere_array_analyse, sphere_array_check)
DISC_PACK = Scenario("disc_pack", "Darcy flow through a random pack of polydisperse discs", PACK, disc_pack_setup,
                     disc_pack_analyse, disc_pack_check)
