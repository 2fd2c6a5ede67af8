"""The Taylor-Green vortex in a periodic box: the decay of a viscous vortex lattice at moderate
Reynolds number, where plain weakly compressible SPH loses its particle order.

2D: box side L, u = U (sin kx cos ky, -cos kx sin ky), k = 2 pi / L, p = p_b + (rho U^2 / 4)
(cos 2kx + cos 2ky), Re = U L / nu. The exact solution decays as exp(-t / T), T = 1 / (2 nu k^2);
times are in units of T. Results: the mode amplitude (the velocity field projected on the mode)
over its exact value, the L2 velocity error against the exact field, the kinetic energy. The
check: at every output the amplitude within 1% of exp(-t / T) and the L2 error below 3%.

3D: box side 2 pi L, u = U (sin x cos y cos z, -cos x sin y cos z, 0) with x in units of L,
p = p_b + (rho U^2 / 16)(cos 2x + cos 2y)(cos 2z + 2), Re = U L / nu (1600 is the transition
benchmark); times are in units of L / U. Results: the kinetic energy per unit mass over U^2 and
its dissipation rate -dE/dt (in U^3 / L) between outputs (no check).

The initial pressure is carried by the particle masses (rho_i = m_i n0 on the lattice). A strain
flow keeps a perfect lattice's symmetry, so that a central-pair regulariser (shifting, the
transport velocity) sees no gradient to act on until the lattice has been drawn into lines along
the outflow of the stagnation points and breaks up at once; ``perturb`` displaces the particles
a little at the start so that it acts from the start. ``method`` is the regulariser: particle
shifting (coefficient ``shifting``), the transport velocity (Adami et al. 2013; ``transport``,
with its extra stress by ``transport_stress``), or none, plain WCSPH (``wcsph``), which fails at
Re = 100; density diffusion (``delta``, with ``density = continuity``) adds to any of them.

The default is the validated setting of docs/moderate-re.md's table: Re = 100, 50 across,
shifting A = 1.5, Wendland C2 at h = 2.25 dx, the lattice displaced by up to 0.05 dx, 20 outputs
to T (amplitude within 0.5%, L2 error 2.4%; 25 s on one CPU core). The failing plain
WCSPH of the old default: ``--set method=wcsph --set kernel=quintic --set h_over_dx=1 --set
perturb=0`` (71% low at T).
"""

import math

import numpy as np

from warpsph.analytic import shear_amplitude
from warpsph.domain import Domain
from warpsph.geometry import lattice
from warpsph.model import Fluid, Model
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario, Setup
from warpsph.terms.common import COMMON, fluid_terms
from warpsph.terms.transport_velocity import TransportVelocity

PARAMS = {
    **COMMON,
    "kernel": Param("wendland_c2", "", "smoothing kernel", choices=("quintic", "wendland_c2")),
    "h_over_dx": Param(2.25, "", "smoothing length / particle spacing (2.25: the smallest L2 error at Re = 100)",
                       low=0.8, high=3.0),
    "n_side": Param(50, "", "particles along each side of the box", low=4, high=4096),
    "Re": Param(100.0, "", "Reynolds number U L / nu", low=0.0, low_open=True),
    "L": Param(1.0, "m", "2D: box side; 3D: length unit (the box side is 2 pi L)", low=0.0, low_open=True),
    "U": Param(1.0, "m/s", "velocity amplitude", low=0.0, low_open=True),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
    "t_end": Param(1.0, "", "end of the run, in units of T = 1 / (2 nu k^2) (2D) or L / U (3D)", low=0.0,
                   low_open=True),
    "outputs": Param(20, "", "output frames, evenly spaced up to t_end", low=1, high=100000),
    "perturb": Param(0.05, "", "random displacement of each lattice particle, uniform within +-perturb dx per axis",
                     low=0.0, high=0.3),
    "seed": Param(1, "", "seed of the displacements", low=0),
    "method": Param("shifting", "", "regularisation of the particle distribution: particle shifting, the transport "
                    "velocity, or none (wcsph: plain weakly compressible SPH, which fails at Re = 100)",
                    choices=("shifting", "transport", "wcsph")),
    "shifting": Param(1.5, "", "particle-shifting coefficient A of method = shifting (du = -A h v_max grad C)",
                      low=0.0, low_open=True, high=10.0),
    "transport": Param(1.0, "", "background pressure of the transport velocity / (rho0 c^2), method = transport",
                       low=0.0, low_open=True),
    "transport_stress": Param(True, "", "with method = transport, its extra stress rho v (v~ - v)"),
}
METHOD_PARAMS = {"shifting": ("shifting",), "transport": ("transport", "transport_stress")}
AMPLITUDE_BOUND, L2_BOUND = 0.01, 0.03  # the bounds (docs/moderate-re.md: 1%; 3%)


def box_side(p: dict) -> float:
    """Side of the periodic box [m]."""
    return p["L"] if p["dim"] == 2 else 2 * math.pi * p["L"]


def time_unit(p: dict) -> float:
    """T = 1 / (2 nu k^2) in 2D, L / U in 3D [s]."""
    if p["dim"] == 2:
        return p["Re"] / (2 * p["U"] * p["L"] * (2 * math.pi / p["L"]) ** 2)
    return p["L"] / p["U"]


def exact_velocity(x: np.ndarray, p: dict, t: float) -> np.ndarray:
    """The exact velocity [m/s] at points x (N, 3) and time t [s] (3D: the initial field's shape)."""
    u = np.zeros_like(x)
    if p["dim"] == 2:
        k = 2 * math.pi / p["L"]
        decay = p["U"] * math.exp(-t / time_unit(p))
        u[:, 0] = decay * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
        u[:, 1] = -decay * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])
        return u
    a, b, c = (x / p["L"]).T
    u[:, 0] = p["U"] * np.sin(a) * np.cos(b) * np.cos(c)
    u[:, 1] = -p["U"] * np.cos(a) * np.sin(b) * np.cos(c)
    return u


def initial_pressure(x: np.ndarray, p: dict) -> np.ndarray:
    """The exact initial pressure above the background [Pa in 3D, N/m in 2D]."""
    q = p["rho0"] * p["U"] ** 2
    if p["dim"] == 2:
        k = 2 * math.pi / p["L"]
        return q / 4 * (np.cos(2 * k * x[:, 0]) + np.cos(2 * k * x[:, 1]))
    a, b, c = (x / p["L"]).T
    return q / 16 * (np.cos(2 * a) + np.cos(2 * b)) * (np.cos(2 * c) + 2)


def check_method(p: dict):
    """A parameter of a method other than ``method`` is refused where it is set: it would do nothing."""
    for method, names in METHOD_PARAMS.items():
        for name in names:
            if p["method"] != method and p[name] != PARAMS[name].default:
                raise ParameterError(f"parameter {name!r} = {p[name]!r} belongs to method = {method}; with method = "
                                     f"{p['method']} it does nothing: set method = {method}, or leave {name} out")


def setup(p: dict) -> Setup:
    check_method(p)
    dim, n, side = p["dim"], p["n_side"], box_side(p)
    dx = side / n
    x = lattice([n] * dim, dx, (0.0, 0.0, 0.0))
    if p["perturb"] > 0:  # break the lattice's symmetry, which a strain flow keeps (see the module docstring)
        x[:, :dim] += p["perturb"] * dx * np.random.default_rng(p["seed"]).uniform(-1.0, 1.0, (len(x), dim))
        x[:, :dim] %= side
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(side, side, side if dim == 3 else 0.0), periodic=(True, True, dim == 3))
    sound = p["U"] / p["mach"]
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"], sound_speed=sound,
                  v_max=p["U"])
    nu = p["U"] * p["L"] / p["Re"]
    terms = fluid_terms({**p, "shifting": p["shifting"] if p["method"] == "shifting" else 0.0}, nu=nu,
                        free_surface=False)
    if p["method"] == "transport":
        terms.append(TransportVelocity(p_background=p["transport"] * p["rho0"] * sound ** 2,
                                       stress=p["transport_stress"]))
    model = Model(fluid=fluid, terms=terms)
    t_end = p["t_end"] * time_unit(p)
    t_out = tuple(t_end * (k + 1) / p["outputs"] for k in range(p["outputs"]))
    density = model.term("pressure").density(initial_pressure(x, p), p["rho0"], model)
    # frames of what the decay and a movie read: no n, rho, P or ids (28 instead of 44 B a particle in 3D)
    return Setup(particles={"x": x, "v": exact_velocity(x, p, 0.0)}, model=model, domain=domain, t_out=t_out,
                 dt=p["dt"], density=density, frame_fields=("position", "velocity", "species"))


def mode_amplitude(x: np.ndarray, v: np.ndarray, p: dict, t: float) -> float:
    """The 2D velocity field v at points x (N, 3) projected on the Taylor-Green mode, over the
    exact amplitude U exp(-t / T) at time t [s]."""
    mode = exact_velocity(x, p, 0.0) / p["U"]
    return float(np.sum(v * mode) / np.sum(mode * mode) / (p["U"] * math.exp(-t / time_unit(p))))


def decay(p: dict, frames) -> dict:
    """At each stored frame: time (in units of ``time_unit``), kinetic energy [J (3D), J/m (2D)], and in
    2D the mode amplitude over its exact value, the L2 velocity error against the exact field, and
    the amplitude of the box's shear modes in the error v - exact over U exp(-t / T) (``shear``,
    analytic.shear_amplitude: the modes to which the vortex is unstable above Re of a few hundred); in 3D
    the kinetic energy per unit mass over U^2 and its dissipation rate -dE/dt in U^3 / L at the
    midpoints between frames."""
    g = frames["particles/all"]
    times = g["velocity/time"][:]
    mass = g["mass"][:].astype(np.float64)
    unit = time_unit(p)
    out = {"time": times / unit, "kinetic_energy": [], "amplitude": [], "l2_error": [], "shear": []}
    for k, t in enumerate(times):
        x = g["position/value"][k].astype(np.float64)
        v = g["velocity/value"][k].astype(np.float64)
        out["kinetic_energy"].append(0.5 * np.sum(mass * np.sum(v * v, axis=1)))
        if p["dim"] == 2:
            exact = exact_velocity(x, p, t)
            out["amplitude"].append(mode_amplitude(x, v, p, t))
            out["l2_error"].append(math.sqrt(np.sum((v - exact) ** 2) / np.sum(exact ** 2)))
            shear = shear_amplitude(x[:, :2] / p["L"], (v - exact)[:, :2])
            out["shear"].append(shear / (p["U"] * math.exp(-t / unit)))
    out = {k: np.asarray(v) for k, v in out.items() if len(v)}
    if p["dim"] == 3:
        e = out["kinetic_energy"] / mass.sum() / p["U"] ** 2
        out["energy"] = e
        out["dissipation_time"] = 0.5 * (out["time"][1:] + out["time"][:-1])
        out["dissipation"] = -np.diff(e) / np.diff(out["time"])
    return out


def check(p: dict, results: dict) -> list:
    """2D: the mode amplitude and the velocity field at every output against the exact solution;
    3D: none (the transition benchmark's reference is the DNS's peak, docs/moderate-re.md)."""
    if p["dim"] == 3:
        return []
    t = results["time"]
    outputs = f"the {len(t) - 1} outputs to t = {t[-1]:g} T"
    # exact: u = U exp(-t / T) (sin kx cos ky, -cos kx sin ky), T = 1 / (2 nu k^2)
    return [Check(f"largest |mode amplitude / U exp(-t / T) - 1| of {outputs}",
                  float(np.max(np.abs(results["amplitude"] - 1))), AMPLITUDE_BOUND, "the exact decay exp(-t / T)"),
            Check(f"largest relative L2 error of the velocity of {outputs}", float(np.max(results["l2_error"])),
                  L2_BOUND, "the exact field U exp(-t / T) (sin kx cos ky, -cos kx sin ky)")]


TAYLOR_GREEN = Scenario("taylor_green", "decaying Taylor-Green vortex in a periodic box (2D or 3D)", PARAMS, setup,
                        decay, check)
