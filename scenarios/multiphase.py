"""Two fluids with pairwise-force surface tension (PF-SPH; seed slides 16-22).

``slab``: a periodic 2D/3D box with a band of fluid a across the middle (|y - L_y/2| < L_y/4) in
fluid b: two flat interfaces normal to y, the Kirkwood-Buff set-up sigma = (L_y/2)<P_yy - P_xx>.
Strengths s_ab come from sigma and theta0 (warpsph.multiphase); the equation of state carries a
background pressure equal and opposite to the bulk pressure of the pairwise force, so the
initial lattice starts near equilibrium.

``drop``: a square (cube) of fluid a relaxing to a circular (spherical) drop in fluid b, periodic.
``wall_drop``: a block of fluid a on the bottom of two solid walls (fluid b elsewhere), periodic
along x (and z), spreading or beading up to the static contact angle theta0.
``layers``: fluid a below fluid b between two solid walls, under gravity along -y: hydrostatic,
dP/dy = -rho_k g in each layer.
"""

import math
import numpy as np

from warpsph.multiphase import pairwise_strengths
from warpsph.model import Fluid, Model, Phase
from warpsph.params import Param, output_times
from warpsph.geometry import Body, HalfSpace, lattice
from warpsph.scenario import COMMON, Scenario, Setup, fluid_terms, solid_and_fluid
from warpsph.solver import Domain
from warpsph.terms.body_force import BodyForce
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
    "density_ratio": Param(1.0, "", "density of fluid b / density of fluid a (same kinematic viscosity)",
                           low=1e-3, high=1e3),
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
    "sigma": Param(1e-5, "N/m (3D), N (2D)", "surface tension of the a-b interface (its capillary speed is the "
                   "scene's velocity scale, which sets the sound speed)", low=0.0, low_open=True),
    "theta0": Param(90.0, "degrees", "static contact angle (in fluid a) on the solid", low=0.0, low_open=True,
                    high=179.999),
    "shape": Param("cosine", "", "pairwise-force shape function", choices=("cosine", "gaussian")),
    "h_int_over_dx": Param(4.5, "", "pairwise-force cut-off / particle spacing (the lattice sums of the "
                           "pairwise energy match the seed's integrals to 1% at 4.5, 21% low at 3)", low=1.0, high=9.0),
    "t_out": output_times((1e-3,)),
}


def two_fluids(p: dict, *, walls: bool = False) -> Model:
    """Fluids a and b (and a solid phase) with pairwise forces from sigma and theta0; the equation of
    state's background pressure cancels the pairwise force's bulk pressure, so the initial lattice
    starts near equilibrium; the random stress where the scenario has kT > 0."""
    dim, dx = p["dim"], p["dx"]
    n = 1.0 / dx**dim
    h_int = p["h_int_over_dx"] * dx
    forces = pairwise_strengths(sigma=p["sigma"], theta0_deg=p["theta0"], n=n, n_solid=n, h_int=h_int, dim=dim,
                                shape=p["shape"])
    # the capillary velocity sqrt(|p_int| / rho) of the lighter fluid bounds the flow speed, or the
    # gravity wave speed sqrt(g H) across the walls; Mach from the common parameter
    rho_b = p["rho0"] * p["density_ratio"]
    gravity = p.get("gravity", 0.0)
    v_max = max(math.sqrt(abs(forces.bulk_pressure) / min(p["rho0"], rho_b)), math.sqrt(gravity * p["n_y"] * dx))
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"],
                  sound_speed=v_max / p["mach"], v_max=v_max,
                  phases=(Phase("a"), Phase("b", rho0=rho_b), Phase("solid", solid=True)), seed=p.get("seed", 0))
    terms = fluid_terms(p, nu=p["nu"], p_background=-forces.bulk_pressure)
    terms.append(Pairwise(shape=p["shape"], strength=tuple(map(tuple, forces.s)), h_int=h_int, sigma=p["sigma"]))
    if p.get("kT", 0.0) > 0:
        terms.append(RandomStress(kT=p["kT"]))
    if walls:
        terms.append(Walls(bodies=walls_of(p["n_y"] * dx, p["slip_length"])))
    if gravity > 0:
        terms.append(BodyForce(g=(0.0, -gravity, 0.0)))
    return Model(fluid=fluid, terms=terms)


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


def drop_setup(p: dict) -> Setup:
    """A square of fluid a (side 2 R, R = drop_radius) in the middle of the box, in fluid b."""
    s = slab_setup(p)
    x = s.particles["x"]
    centre = np.array([p["n_x"], p["n_y"], p["n_x"]])[:p["dim"]] * p["dx"] / 2
    inside = np.all(np.abs(x[:, :p["dim"]] - centre) < p["drop_radius"] * math.sqrt(math.pi) / 2, axis=1)
    s.particles["phase"] = np.where(inside, FLUID_A, FLUID_B)  # the square has the area of the circle
    return s


START_ASPECT = {"film": 2.0, "block": 1.0, "column": 0.5}  # half-width / w of the starting block of fluid a
WALLS = {**PARAMS, "kT": Param(0.0, "J", "thermal energy of the random stress (0: none)", low=0.0),
         "seed": Param(0, "", "seed of the random stress", low=0),
         "n_y": Param(32, "", "fluid particles between the walls", low=8, high=4096),
         "gravity": Param(0.0, "m/s^2", "gravity along -y", low=0.0),
         "slip_length": Param(0.0, "m", "Navier slip length of both walls (0: no slip, inf: free slip)", low=0.0,
                              infinite=True)}
WALL_DROP_PARAMS = {**WALLS, "start": Param("block", "", "starting shape of the drop", choices=tuple(START_ASPECT)),
                    "n_x": Param(72, "", "particles along x (and z in 3D)", low=4, high=4096),
                    "drop_radius": Param(1.2e-4, "m", "radius of the half-disk (half-ball) of the drop's area (volume)",
                                         low=0.0, low_open=True)}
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
SLAB = Scenario("slab", "periodic slab of fluid a in fluid b: two flat PF-SPH interfaces", PARAMS, slab_setup)
DROP = Scenario("drop", "a square of fluid a relaxing to a circular (2D) or spherical drop in fluid b",
                {**PARAMS, "drop_radius": Param(1.2e-4, "m", "radius of the drop once round", low=0.0, low_open=True)},
                drop_setup)
WALL_DROP = Scenario("wall_drop", "a block of fluid a on a solid wall settling to the static contact angle theta0",
                     WALL_DROP_PARAMS, wall_drop_setup)
LAYERS = Scenario("layers", "fluid a below fluid b between walls, under gravity: hydrostatic in each layer",
                  LAYERS_PARAMS, layers_setup, layers_analyse)
