"""A periodic box of fluid with random initial velocities: conservation checks and benchmarks."""

import numpy as np

from warpsph.model import Fluid, Model
from warpsph.params import Param
from warpsph.geometry import lattice
from warpsph.scenario import COMMON, Scenario, Setup, fluid_terms
from warpsph.solver import Domain

BOX = {  # what every periodic box shares
    **COMMON,
    "n_side": Param(16, "", "particles along each side", low=2, high=4096),
    "dx": Param(1e-3, "m", "particle spacing", low=0.0, low_open=True),
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity (0: inviscid)", low=0.0),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
}

PARAMS = {
    **BOX,
    "v_rms": Param(1e-4, "m/s", "rms of the random initial velocity per component", low=0.0),
    "seed": Param(1, "", "seed of the initial velocities", low=0),
    "t_out": Param((0.1,), "s", "output times (the run ends at the last)", low=0.0, low_open=True),
}


def box_domain(p: dict) -> Domain:
    """The periodic box of n_side^dim lattice spacings dx."""
    side = p["n_side"] * p["dx"]
    return Domain(lo=(0.0, 0.0, 0.0), hi=(side, side, side if p["dim"] == 3 else 0.0),
                  periodic=(True, True, p["dim"] == 3))


def periodic_box(p: dict, *, v_max: float, t_out, v=None, terms=(), seed: int = 0) -> Setup:
    """A lattice filling a periodic box of n_side^dim particles, with the COMMON terms and ``terms``."""
    dim, dx, n = p["dim"], p["dx"], p["n_side"]
    x = lattice([n] * dim, dx, (0.0, 0.0, 0.0))
    domain = box_domain(p)
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"],
                  sound_speed=v_max / p["mach"], v_max=v_max, seed=seed)
    model = Model(fluid=fluid, terms=[*fluid_terms(p, nu=p["nu"], free_surface=False), *terms])
    particles = {"x": x, "v": np.zeros_like(x) if v is None else v}
    return Setup(particles=particles, model=model, domain=domain, t_out=tuple(t_out), dt=p["dt"])


def setup(p: dict) -> Setup:
    n = p["n_side"] ** p["dim"]
    v = np.zeros((n, 3))
    v[:, :p["dim"]] = np.random.default_rng(p["seed"]).normal(0.0, p["v_rms"], (n, p["dim"]))
    v -= v.mean(axis=0)
    return periodic_box(p, v_max=max(3 * p["v_rms"], 1e-12), t_out=p["t_out"], v=v)


def analyse(p, frames) -> dict:
    """Total momentum [kg m/s] at each stored frame."""
    g = frames["particles/all"]
    mass = g["mass"][:]
    return {"time": g["velocity/time"][:],
            "momentum": np.einsum("i,tij->tj", mass, g["velocity/value"][:].astype(np.float64))}


BOX_SCENARIO = Scenario("box", "periodic fluid box with random velocities", PARAMS, setup, analyse)
