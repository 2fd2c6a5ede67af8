"""A periodic box of fluid with random initial velocities: conservation checks and benchmarks.

The check: the total momentum stays at its initial value to float32 rounding, 1e-6 of sum m |v|
per 1000 steps (the issue's bound; the default runs 1056 steps, 3 s on one CPU core)."""

import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import lattice
from warpsph.model import Fluid, Model
from warpsph.params import Param, output_times
from warpsph.scenario import Check, Scenario, Setup
from warpsph.terms.common import COMMON, fluid_terms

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
    "t_out": output_times((20.0, 40.0, 60.0, 80.0)),
}
DRIFT_PER_1000_STEPS = 1e-6  # float32 rounding of the per-particle sums (tests/test_conservation.py)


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


def lattice_count(p: dict) -> int:
    """The particles of a box of n_side^dim."""
    return p["n_side"] ** p["dim"]


def setup(p: dict) -> Setup:
    n = lattice_count(p)
    v = np.zeros((n, 3))
    v[:, :p["dim"]] = np.random.default_rng(p["seed"]).normal(0.0, p["v_rms"], (n, p["dim"]))
    v -= v.mean(axis=0)
    return periodic_box(p, v_max=max(3 * p["v_rms"], 1e-12), t_out=p["t_out"], v=v)


def analyse(p, frames) -> dict:
    """Total momentum [kg m/s] at each stored frame, and its drift |P(t) - P(0)| / sum m |v(0)|."""
    g = frames["particles/all"]
    mass = g["mass"][:].astype(np.float64)
    v = g["velocity/value"][:].astype(np.float64)
    momentum = np.einsum("i,tij->tj", mass, v)
    return {"time": g["velocity/time"][:], "step": g["velocity/step"][:], "momentum": momentum,
            "momentum_drift": np.linalg.norm(momentum - momentum[0], axis=1) / (mass @ np.linalg.norm(v[0], axis=1))}


def check(p, results):
    """Pair forces antisymmetric bit for bit: the momentum is conserved to float32 rounding."""
    steps = int(results["step"][-1])
    return [Check(f"largest |P(t) - P(0)| / sum m |v(0)| over {steps} steps", float(np.max(results["momentum_drift"])),
                  DRIFT_PER_1000_STEPS * max(1.0, steps / 1000), "momentum conservation, 1e-6 per 1000 steps")]


BOX_SCENARIO = Scenario("box", "periodic fluid box with random velocities", PARAMS, setup, analyse, check,
                        count=lattice_count)
