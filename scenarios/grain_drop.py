"""A drop of fluid a on a solid grain (a disc in 2D, a sphere in 3D) in fluid b, periodic: the
static contact angle on a curved solid against Young's law.

The grain, of radius R_c = ``grain_ratio`` R_d, sits below the centre of a periodic square
(cube) of side n_x dx; fluid a starts as a disc (ball) of radius R_d = ``drop_radius`` above the
grain's top, its centre where the two circles meet at ``start_angle``, and settles to theta0 with
the random stress that frees the contact line from the particle wall's pinning (as ``wall_drop``;
a start on each side of theta0 brackets what pinning remains). The angle is measured
inside fluid a from the two circles (spheres), the one fitted to the a-b interface away from the
grain's layer and the grain's own (warpsph.grain_angle).
"""

import math

import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import Ball, Body
from warpsph.grain_angle import grain_contact_angle
from warpsph.model import Model
from warpsph.params import Param, ParameterError, output_times
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.scenarios.multiphase import CONTACT_ANGLE_BOUND, FLUID_A, FLUID_B, SOLID, WALL_DROP_PARAMS, two_fluids
from warpsph.terms.walls import Walls


def grain(p: dict) -> Ball:
    """The grain [m]: centred along x (and z), R_d below the box's middle, so that the grain and the
    drop on its top sit in the middle of the box."""
    side = p["n_x"] * p["dx"]
    return Ball((side / 2, side / 2 - p["drop_radius"], side / 2 if p["dim"] == 3 else 0.0),
                p["grain_ratio"] * p["drop_radius"])


def grain_drop_setup(p: dict) -> Setup:
    dim, dx, side = p["dim"], p["dx"], p["n_x"] * p["dx"]
    ball, margin = grain(p), 2 * p["h_int_over_dx"] * dx
    if 2 * (ball.radius + p["drop_radius"]) + margin > side:
        raise ParameterError(f"parameter 'n_x' = {p['n_x']} is not allowed: the grain and the drop, "
                             f"2 (R_c + R_d) = {2 * (ball.radius + p['drop_radius']):.3g} m, and the pairwise force's "
                             f"range on either side need a box of at least {2 * (ball.radius + p['drop_radius']) + margin:.3g} m; "
                             f"allowed: n_x >= {math.ceil((2 * (ball.radius + p['drop_radius']) + margin) / dx)}")
    bodies = (Body("grain", ball),)
    fluids = two_fluids({**p, "n_y": p["n_x"]})  # n_y: the height of a gravity wave (none here)
    model = Model(fluid=fluids.fluid, terms=[*fluids.terms, Walls(bodies=bodies)])
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(side, side, side if dim == 3 else 0.0), periodic=(True, True, dim == 3))
    # the disc's centre at d from the grain's, d^2 = R_d^2 + R_c^2 - 2 R_d R_c cos(start_angle)
    r_d, r_c = p["drop_radius"], ball.radius
    d = math.sqrt(r_d ** 2 + r_c ** 2 - 2 * r_d * r_c * math.cos(math.radians(p["start_angle"])))
    top = np.asarray(ball.centre) + np.array([0.0, d, 0.0])

    def drop(x):
        return np.where(np.linalg.norm(x - top, axis=1) < r_d, FLUID_A, FLUID_B)

    particles, filling = solid_and_fluid(bodies, domain, model.fluid, solid_phase=SOLID, fluid_phase=drop)
    return Setup(particles=particles, model=model, domain=domain, t_out=p["t_out"], dt=p["dt"],
                 porosity=(filling.porosity, filling.geometric_porosity))


def grain_drop_analyse(p, frames) -> dict:
    """The contact angle [degrees] at each stored time after the start, and its mean over the second
    half of those times (the drop's capillary oscillation and the thermal scatter averaged)."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    later = np.nonzero(times > 0)[0]
    ball = grain(p)
    angles = []
    for k in later:
        try:
            angles.append(grain_contact_angle(g["position/value"][k], g["species/value"][k], FLUID_A, FLUID_B,
                                              p["dx"], ball.centre, ball.radius, p["h_int_over_dx"] * p["dx"]))
        except ValueError:  # the drop spread over the grain or left it
            angles.append(math.nan)
    angles = np.array(angles)
    return {"time": times[later], "theta": angles, "settled_theta": float(angles[len(angles) // 2:].mean())}


def grain_drop_check(p, results):
    t = results["time"]
    first = t[len(t) // 2]
    return [Check(f"|theta - theta0| [degrees] on a grain of R_c = {p['grain_ratio']:g} R_d, theta the contact "
                  f"angle's mean over t = {first:g} ... {t[-1]:g} s", abs(results["settled_theta"] - p["theta0"]),
                  CONTACT_ANGLE_BOUND, f"Young's law, the static angle theta0 = {p['theta0']:g} degrees")]


PARAMS = {**{k: v for k, v in WALL_DROP_PARAMS.items() if k not in ("start", "n_y", "gravity", "slip_length")},
          "n_x": Param(60, "", "particles along each side of the periodic box", low=8, high=4096),
          "theta0": Param(90.0, "degrees", "static contact angle (in fluid a) on the solid", low=0.0, low_open=True,
                          high=179.999),
          "kT": Param(2.45e-12, "J", "thermal energy of the random stress (0: none); the default, a thermal speed "
                      "(kB T / m)^(1/2) of 0.2 the capillary speed at the default sigma and dx (twice wall_drop's), "
                      "frees the line on the lattice-cut curved wall, which pins it at 0.1 (theta0 = 60 stopped at "
                      "65.8 from a start at 80.4)", low=0.0),
          "start_angle": Param(90.0, "degrees", "contact angle of the starting disc (ball) with the grain",
                               low=0.0, low_open=True, high=179.999),
          "grain_ratio": Param(2.0, "", "grain radius R_c / drop radius R_d", low=0.0, low_open=True),
          "drop_radius": Param(8e-5, "m", "radius R_d of the drop's starting disc (ball)",
                               low=0.0, low_open=True),
          # 2000 steps, about five capillary times of the default drop: the default (theta0 = start_angle)
          # checks that the drop holds its angle; the study grain-angles lets the line move to theta0
          # from either side
          "t_out": output_times(tuple(round(k * 1.375e-3, 7) for k in range(1, 21)))}
GRAIN_DROP = Scenario("grain_drop", "a drop of fluid a on a solid disc (sphere) settling to the static contact angle "
                      "theta0", PARAMS, grain_drop_setup, grain_drop_analyse, grain_drop_check)
