"""Circular Couette (Taylor-Couette) flow in 2D: fluid between an inner cylinder of radius a and an
outer one of radius R = 2 a, one of them turning at Omega about the common axis, the other at rest.

Each cylinder's surface turns along itself while its particles stay in place (``Body.spin``: the
surface of a body of revolution moves along itself, so nothing in the geometry changes). The
particles sit on rings about the axis (warpsph.geometry.rings), which slide along themselves as
the rows of a channel's lattice do; a square lattice cut by the circles would stir the slow flow
with its relaxation. The viscosity takes its central form (``viscous_form = central``, the
default here): Morris's form has the traction mu (n . grad) v, which gives 5/8 of the torque when
the inner cylinder turns.

At Re = Omega r_turning (R - a) / nu <= 1 the steady flow is u_theta(r) = A r + B / r with, for the
inner cylinder turning, A = -Omega a^2 / (R^2 - a^2) and B = Omega a^2 R^2 / (R^2 - a^2), and for the
outer one A = Omega R^2 / (R^2 - a^2), B = -Omega a^2 R^2 / (R^2 - a^2); the torque on the inner
cylinder per unit length is 4 pi mu Omega a^2 R^2 / (R^2 - a^2) in size, either way (Landau and
Lifshitz, Fluid Mechanics, section 18). The results: the relative L2 error of the profile (u_theta
averaged ring by ring) and of the particles' own u_theta (their scatter about the profile
included), and the torque on the inner cylinder over the exact one, each the mean over the last
quarter of the frames; the checks bound the profile's error and the torque's by 1% and 2% at 40
rings across the gap (the issue's bounds), and by those times 40 / n_gap below (``bounds``).
"""

import dataclasses
import math

import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import HEXAGONAL, Ball, Body, Box, rings
from warpsph.kernels.smoothing import get_kernel
from warpsph.model import Fluid, Model, Phase
from warpsph.params import Param
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.terms.common import COMMON, fluid_terms
from warpsph.terms.walls import Walls

PARAMS = {
    **COMMON,
    "dim": Param(2, "", "spatial dimension (2D only)", low=2, high=2),
    "n_gap": Param(10, "", "rings of particles across the gap R - a", low=4, high=4096),
    "gap": Param(1e-3, "m", "the gap R - a (a = gap, R = 2 gap: a / R = 0.5)", low=0.0, low_open=True),
    "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
    "re": Param(1.0, "", "Reynolds number Omega r_turning (R - a) / nu", low=0.0, low_open=True, high=1.0),
    "turning": Param("inner", "", "which cylinder turns", choices=("inner", "outer")),
    "t_end": Param(1.5, "(R - a)^2 / nu", "end time, in units of the viscous time of the gap", low=0.0,
                   low_open=True),
    "frames": Param(20, "", "frames stored", low=4, high=10000),
    "viscous_form": dataclasses.replace(COMMON["viscous_form"], default="central"),
}
PROFILE_BOUND, TORQUE_BOUND = 0.01, 0.02  # the bounds at 40 across


def bounds(n_gap: int) -> tuple:
    """The profile's and the torque's bounds at ``n_gap`` rings across: the issue's at 40 and above,
    times 40 / n_gap below (first order in the spacing; the taylor-couette study measures 10, 20
    and 40 across)."""
    scale = max(1.0, 40.0 / n_gap)
    return PROFILE_BOUND * scale, TORQUE_BOUND * scale


def radii(p) -> tuple:
    return p["gap"], 2.0 * p["gap"]


def spin_rate(p) -> float:
    """Omega [rad/s] of the turning cylinder at the Reynolds number ``re``."""
    a, r = radii(p)
    return p["re"] * p["nu"] / ((a if p["turning"] == "inner" else r) * p["gap"])


def exact_profile(p, r):
    """u_theta(r) [m/s] of the steady flow."""
    a, big_r = radii(p)
    omega, span = spin_rate(p), big_r ** 2 - a ** 2
    if p["turning"] == "inner":
        return -omega * a ** 2 / span * r + omega * a ** 2 * big_r ** 2 / span / r
    return omega * big_r ** 2 / span * r - omega * a ** 2 * big_r ** 2 / span / r


def exact_torque(p) -> float:
    """|torque| per unit length on the inner cylinder [N m / m], 4 pi mu Omega a^2 R^2 / (R^2 - a^2)."""
    a, big_r = radii(p)
    return 4 * math.pi * p["rho0"] * p["nu"] * spin_rate(p) * a ** 2 * big_r ** 2 / (big_r ** 2 - a ** 2)


def spacings(p) -> tuple:
    """(ring spacing, particle spacing dx) [m]: n_gap rings across the gap, hexagonal along them
    (warpsph.geometry.rings), dx^2 the area of a particle."""
    ring = p["gap"] / p["n_gap"]
    return ring, ring * math.sqrt(HEXAGONAL)


def half_width(p) -> float:
    """Half the side of the square domain [m], a whole number of dx: R and the outer cylinder's
    layers of solid particles, its centre the cylinders' axis."""
    _, dx = spacings(p)
    return (math.ceil((radii(p)[1] + get_kernel(p["kernel"]).support(p["h_over_dx"] * dx)) / dx) + 1) * dx


def setup(p) -> Setup:
    a, big_r = radii(p)
    ring, dx = spacings(p)
    h = p["h_over_dx"] * dx
    half = half_width(p)
    centre = (half, half, 0.0)
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(2 * half, 2 * half, 0.0), periodic=(False, False, False))
    omega = (0.0, 0.0, spin_rate(p))
    still = (0.0, 0.0, 0.0)
    bodies = (Body("inner", Ball(centre, a), spin=omega if p["turning"] == "inner" else still, centre=centre),
              Body("outer", Box((-half, -half, -1.0), (3 * half, 3 * half, 1.0)) - Ball(centre, big_r),
                   spin=omega if p["turning"] == "outer" else still, centre=centre))
    v_max = spin_rate(p) * (a if p["turning"] == "inner" else big_r)
    fluid = Fluid(dim=2, kernel=p["kernel"], h=h, dx=dx, rho0=p["rho0"], sound_speed=v_max / p["mach"], v_max=v_max,
                  phases=(Phase("fluid"), Phase("wall", solid=True)))
    layers = math.ceil(fluid.support / ring) * ring  # the solid within r_c of each surface
    particles, filling = solid_and_fluid(bodies, domain, fluid, solid_phase=1,
                                         points=rings(centre, a - layers, big_r + layers, ring, HEXAGONAL))
    t_end = p["t_end"] * p["gap"] ** 2 / p["nu"]
    return Setup(particles=particles, model=Model(fluid=fluid, terms=fluid_terms(p, nu=p["nu"]) + [Walls(bodies=bodies)]),
                 domain=domain, t_out=tuple(np.linspace(t_end / p["frames"], t_end, p["frames"])), dt=p["dt"],
                 porosity=(filling.porosity, filling.geometric_porosity))


def analyse(p, frames) -> dict:
    """At each frame: the profile's relative L2 error, sqrt(sum_k N_k (u_k - u_exact(r_k))^2 / sum_k
    N_k u_exact(r_k)^2) over the rings k of N_k particles (u_k, r_k their mean u_theta and radius; a
    particle's ring is that of its start), the particles' own (their scatter about the profile
    included), and the inner cylinder's torque over the exact one; each as the mean over the last
    quarter of the frames; the last frame's profile u_k / (Omega r_turning) against (r_k - a) / (R - a)."""
    g = frames["particles/all"]
    fluid = g["body/value"][0] < 0
    x = g["position/value"][:, fluid].astype(np.float64)
    v = g["velocity/value"][:, fluid].astype(np.float64)
    d = x[..., :2] - half_width(p)
    r = np.linalg.norm(d, axis=-1)
    u = (d[..., 0] * v[..., 1] - d[..., 1] * v[..., 0]) / r
    a, big_r = radii(p)
    ring = np.clip(((r[0] - a) / (big_r - a) * p["n_gap"]).astype(int), 0, p["n_gap"] - 1)
    counts = np.bincount(ring, minlength=p["n_gap"])
    ring_r = np.stack([np.bincount(ring, row, p["n_gap"]) for row in r]) / counts
    ring_u = np.stack([np.bincount(ring, row, p["n_gap"]) for row in u]) / counts
    exact_ring = exact_profile(p, ring_r)
    profile = np.sqrt(np.sum(counts * (ring_u - exact_ring) ** 2, axis=1) / np.sum(counts * exact_ring ** 2, axis=1))
    exact = exact_profile(p, r)
    particles = np.sqrt(np.sum((u - exact) ** 2, axis=1) / np.sum(exact ** 2, axis=1))
    torque = np.abs(frames["observables/bodies/torque/value"][:, 0, 2]) / exact_torque(p)
    last = slice(-max(len(profile) // 4, 1), None)
    speed = spin_rate(p) * (a if p["turning"] == "inner" else big_r)
    return {"time": g["position/time"][:], "profile_error": profile, "particle_error": particles,
            "torque_over_exact": torque, "mean_profile_error": float(profile[last].mean()),
            "mean_particle_error": float(particles[last].mean()), "mean_torque_over_exact": float(torque[last].mean()),
            "ring_position": (ring_r[-1] - a) / (big_r - a), "ring_speed": ring_u[-1] / speed}


def check(p, results) -> list:
    profile, torque = bounds(p["n_gap"])
    return [Check(f"relative L2 error of the profile u_theta(r) over the rings, mean over the last quarter of the "
                  f"frames, {p['n_gap']} across", results["mean_profile_error"], profile,
                  "the steady circular Couette profile A r + B / r"),
            Check("|torque on the inner cylinder / (4 pi mu Omega a^2 R^2 / (R^2 - a^2)) - 1|, mean over the last "
                  "quarter", abs(results["mean_torque_over_exact"] - 1.0), torque,
                  "the torque of the steady circular Couette flow")]


TAYLOR_COUETTE = Scenario("taylor_couette", "2D circular Couette flow between a turning and a resting cylinder",
                          PARAMS, setup, analyse, check)
