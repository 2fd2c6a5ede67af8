"""A periodic box of fluid with random initial velocities: conservation checks and benchmarks."""

import numpy as np

from warpsph.params import Param
from warpsph.scenario import COMMON, Scenario, Setup, lattice
from warpsph.solver import Domain, FluidConfig

PARAMS = {
    **COMMON,
    "n_side": Param(16, "", "particles along each side", low=2, high=4096),
    "dx": Param(1e-3, "m", "particle spacing", low=0.0, low_open=True),
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
    "v_rms": Param(1e-4, "m/s", "rms of the random initial velocity per component", low=0.0),
    "seed": Param(1, "", "seed of the initial velocities", low=0),
    "t_out": Param((0.1,), "s", "output times (the run ends at the last)", low=0.0, low_open=True),
}


def setup(p: dict) -> Setup:
    dim, dx, n = p["dim"], p["dx"], p["n_side"]
    x = lattice([n] * dim, dx, (0.0, 0.0, 0.0))
    v = np.zeros_like(x)
    v[:, :dim] = np.random.default_rng(p["seed"]).normal(0.0, p["v_rms"], (len(x), dim))
    v[:, :dim] -= v[:, :dim].mean(axis=0)
    side = n * dx
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(side, side, side if dim == 3 else 0.0),
                    periodic=(True, True, dim == 3))
    v_max = max(3 * p["v_rms"], 1e-12)
    cfg = FluidConfig(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"],
                      sound_speed=v_max / p["mach"], nu=p["nu"], v_max=v_max, eos=p["eos"],
                      viscous_renormalise=p["viscous_renormalise"])
    return Setup(particles={"x": x, "v": v}, fluid=cfg, domain=domain, t_out=p["t_out"], dt=p["dt"])


def analyse(p, frames) -> dict:
    """Total momentum [kg m/s] at each stored frame."""
    g = frames["particles/all"]
    mass = g["mass"][:]
    return {"time": g["velocity/time"][:],
            "momentum": np.einsum("i,tij->tj", mass, g["velocity/value"][:].astype(np.float64))}


BOX = Scenario("box", "periodic fluid box with random velocities", PARAMS, setup, analyse)
