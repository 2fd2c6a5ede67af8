"""Lid-driven cavity flow in 2D at Re = U L / nu = 100 (Ghia, Ghia and Shin 1982): a square L x L
of fluid closed by no-slip walls, its lid's surface sliding along x at U while the lid's particles
stay in place (``Body.slide``: no periodic axis, and no moving corner particles).

The results: u along the vertical centreline and v along the horizontal one at Ghia's points
(Shepard averages of the particles within 2 dx), each the mean over the frames of the last 5 L / U,
and their rms deviation from Ghia's table in units of U; the kinetic energy at each frame. The
checks: each rms deviation within the bound of the resolution (``rms_bound``), and the flow
steady: the mean kinetic energy over the last 5 L / U and over the 5 L / U before agree within
three standard errors (the particles' noise, a few % of U, puts the KE's own scatter at about 1%).
"""

import math

import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import Body, Box
from warpsph.kernels.smoothing import get_kernel
from warpsph.measure import block_mean
from warpsph.model import Fluid, Model, Phase
from warpsph.params import Param
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.terms.common import COMMON, fluid_terms
from warpsph.terms.walls import Walls

PARAMS = {
    **COMMON,
    "dim": Param(2, "", "spatial dimension (2D only)", choices=(2,)),
    "n_across": Param(20, "", "particles across the cavity", low=8, high=4096),
    "side": Param(1e-3, "m", "side L of the cavity", low=0.0, low_open=True),
    "lid_speed": Param(1e-2, "m/s", "speed U of the lid's surface", low=0.0, low_open=True),
    "rho0": Param(1e3, "kg/m^3", "fluid density", low=0.0, low_open=True),
    "t_end": Param(20.0, "L / U", "end time (the steadiness is measured over its last 5 L / U)", low=10.0),
    "frames": Param(80, "", "frames stored (the last 5 L / U's are averaged)", low=8, high=100000),
    "shifting": Param(2.0, "", "particle-shifting coefficient A (keeps the particles spread in the vortex); 0: off",
                      low=0.0, high=10.0),
}

RE = 100.0  # U L / nu, that of Ghia's table
# Ghia, Ghia and Shin (1982), Re = 100: u / U along x = L / 2 (their table I), v / U along y = L / 2 (table II)
GHIA_Y = (0.0, 0.0547, 0.0625, 0.0703, 0.1016, 0.1719, 0.2813, 0.4531, 0.5, 0.6172, 0.7344, 0.8516, 0.9531, 0.9609,
          0.9688, 0.9766, 1.0)
GHIA_U = (0.0, -0.03717, -0.04192, -0.04775, -0.06434, -0.10150, -0.15662, -0.21090, -0.20581, -0.13641, 0.00332,
          0.23151, 0.68717, 0.73722, 0.78871, 0.84123, 1.0)
GHIA_X = (0.0, 0.0625, 0.0703, 0.0781, 0.0938, 0.1563, 0.2266, 0.2344, 0.5, 0.8047, 0.8594, 0.9063, 0.9453, 0.9531,
          0.9609, 0.9688, 1.0)
GHIA_V = (0.0, 0.09233, 0.10091, 0.10890, 0.12317, 0.16077, 0.17507, 0.17527, 0.05454, -0.24533, -0.22445, -0.16914,
          -0.10313, -0.08864, -0.07391, -0.05906, 0.0)


def rms_bound(n_across: int):
    """The rms deviation from Ghia's table allowed at ``n_across``: the issue's 0.01 U at 100 across
    and 0.02 U at 50; 0.05 U from 20 across (the default, 20 across to 20 L / U, gave 0.036 U for u
    and 0.013 U for v; a lid whose slide the fluid does not see leaves it at rest, 0.4 U off); None
    below 20 (the steadiness only)."""
    return 0.01 if n_across >= 100 else 0.02 if n_across >= 50 else 0.05 if n_across >= 20 else None


def setup(p) -> Setup:
    L, dx = p["side"], p["side"] / p["n_across"]
    h = p["h_over_dx"] * dx
    layers = math.ceil(get_kernel(p["kernel"]).support(h) / dx)
    m = layers * dx
    domain = Domain(lo=(-m, -m, 0.0), hi=(L + m, L + m, 0.0), periodic=(False, False, False))
    far = 2 * m  # the boxes reach past the domain, so that their outer faces cut no particle
    walls = Box((-far, -far, -1.0), (L + far, L, 1.0)) - Box((0.0, 0.0, -2.0), (L, L + far, 2.0))
    bodies = (Body("walls", walls), Body("lid", Box((-far, L, -1.0), (L + far, L + far, 1.0)),
                                         slide=(p["lid_speed"], 0.0, 0.0)))
    U = p["lid_speed"]
    fluid = Fluid(dim=2, kernel=p["kernel"], h=h, dx=dx, rho0=p["rho0"], sound_speed=U / p["mach"], v_max=U,
                  phases=(Phase("fluid"), Phase("wall", solid=True)))
    particles, filling = solid_and_fluid(bodies, domain, fluid, solid_phase=1)
    terms = fluid_terms(p, nu=U * L / RE, free_surface=False) + [Walls(bodies=bodies)]
    t_end = p["t_end"] * L / U
    return Setup(particles=particles, model=Model(fluid=fluid, terms=terms), domain=domain,
                 t_out=tuple(np.linspace(t_end / p["frames"], t_end, p["frames"])), dt=p["dt"],
                 porosity=(filling.porosity, filling.geometric_porosity))


def shepard_average(x, values, points, radius: float) -> np.ndarray:
    """Shepard averages of ``values`` of the particles at x (N, 2) [m] at ``points`` (M, 2), with
    Wendland C2 weights (1 - q)^4 (4 q + 1), q = r / ``radius`` < 1."""
    out = np.empty(len(points))
    for a, q in enumerate(points):
        s = np.minimum(np.linalg.norm(x - q, axis=1) / radius, 1.0)
        w = (1 - s) ** 4 * (4 * s + 1)
        out[a] = np.sum(w * values) / np.sum(w)
    return out


def analyse(p, frames) -> dict:
    """u along x = L / 2 and v along y = L / 2 at Ghia's points, each the mean over the frames of
    the last 5 L / U (the particles' velocities carry a noise of a few % of U, whose time average
    goes down with the frames), their rms deviation from Ghia's table / U; the kinetic energy at
    each frame, and its mean over the last 5 L / U and over the 5 L / U before, with their standard
    errors (block means)."""
    g = frames["particles/all"]
    fluid = g["body/value"][0] < 0
    L, U = p["side"], p["lid_speed"]
    radius = 2.0 * L / p["n_across"]
    inner = slice(1, -1)  # Ghia's end points lie on the walls
    up = np.stack([np.full(len(GHIA_Y), 0.5 * L), np.asarray(GHIA_Y) * L], axis=1)[inner]
    across = np.stack([np.asarray(GHIA_X) * L, np.full(len(GHIA_X), 0.5 * L)], axis=1)[inner]
    times = g["position/time"][:]
    mass = g["mass"][:][fluid].astype(np.float64)
    energy, last_u, last_v = [], [], []
    window = times > times[-1] - 5 * L / U
    for k in range(len(times)):
        v = g["velocity/value"][k][fluid, :2].astype(np.float64)
        energy.append(0.5 * float(np.sum(mass * np.sum(v ** 2, axis=1))))
        if window[k]:
            x = g["position/value"][k][fluid, :2].astype(np.float64)
            last_u.append(shepard_average(x, v[:, 0], up, radius) / U)
            last_v.append(shepard_average(x, v[:, 1], across, radius) / U)
    energy = np.array(energy)
    before = (times > times[-1] - 10 * L / U) & ~window
    (e_last, s_last), (e_before, s_before) = block_mean(energy[window], 5), block_mean(energy[before], 5)
    u, w = np.mean(last_u, axis=0), np.mean(last_v, axis=0)
    return {"time": times, "kinetic_energy": energy, "u_centreline_over_U": u, "v_centreline_over_U": w,
            "u_rms_over_U": float(np.sqrt(np.mean((u - np.asarray(GHIA_U)[inner]) ** 2))),
            "v_rms_over_U": float(np.sqrt(np.mean((w - np.asarray(GHIA_V)[inner]) ** 2))),
            "energy_change_last_5": float(e_last / e_before - 1.0),
            "energy_change_error": float(np.hypot(s_last, s_before) / e_before)}


def check(p, results) -> list:
    change, error = results["energy_change_last_5"], results["energy_change_error"]
    checks = [Check(f"|mean KE over the last 5 L / U / mean KE over the 5 L / U before - 1| / (3 standard errors of "
                    f"{error:.2g})", abs(change) / (3 * error), 1.0, "a steady flow")]
    bound = rms_bound(p["n_across"])
    if bound is not None:
        for name, table in (("u", "u along x = L / 2"), ("v", "v along y = L / 2")):
            checks.append(Check(f"rms deviation of {table} / U, mean over the last 5 L / U",
                                results[f"{name}_rms_over_U"], bound, "Ghia, Ghia and Shin (1982), Re = 100"))
    return checks


CAVITY = Scenario("cavity", "lid-driven cavity flow at Re = 100 (Ghia, Ghia and Shin 1982)", PARAMS, setup,
                  analyse, check)
