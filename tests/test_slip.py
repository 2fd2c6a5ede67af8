"""Navier slip walls (warpsph.terms.navier_slip): steady and start-up slip channels against their
profiles, l -> 0 and l = inf, 3D, and bad input. The curved wall (a pipe with slip) is in
test_solids.py, the temperature next to slip walls in test_thermal_walls.py; the resolutions,
the cylinder array and the charts are the studies slip-channels and slip-cylinders."""

import math

import h5py
import numpy as np
import pytest

from warpsph.domain import Domain
from warpsph.geometry import Body, Box, HalfSpace, Shape
from warpsph.model import Fluid, Model, Phase
from warpsph.params import ParameterError
from warpsph.run import run
from warpsph.scenario import Scenario, Setup, solid_and_fluid
from warpsph.scenarios import get_scenario
from warpsph.scenarios.channel import POISEUILLE
from warpsph.studies.slip import steady_time
from warpsph.terms.common import fluid_terms
from warpsph.terms.walls import Walls

H, NU = 1e-3, 1e-6  # the channels' width [m] and viscosity [m^2/s] (their defaults)


def errors(flow, overrides, tmp_path):
    return run(get_scenario(flow), overrides, out_dir=str(tmp_path), device="cpu", quiet=True,
               log=lambda *_: None).results["l2_error"]


@pytest.mark.parametrize("flow", ["poiseuille", "couette"])
@pytest.mark.parametrize("ratio", [0.01, 0.1, pytest.param(1.0, marks=pytest.mark.slow)])
def test_steady_slip_profiles(tmp_path, flow, ratio):
    # 20 across, after 12 decay times of the slowest mode: u = F/(2 nu) (y (H - y) + H l) and
    # u = U (y + l)/(H + 2 l) within 1e-3 (measured 1.4e-4 to 7.6e-4); no slip would be off by
    # 4 l / H / (1 + 4 l / H) and l / H / (1 + 2 l / H) at least (4% and 1% at l / H = 0.01)
    slip = ratio * H
    e = errors(flow, {"n_across": 20, "slip_length": slip, "t_out": (steady_time(H, NU, slip),)}, tmp_path)
    assert e[-1] < 1e-3, f"{flow}, l/H = {ratio}: L2 error {e[-1]:.2e}"


def test_startup_slip_poiseuille_follows_the_eigen_series(tmp_path):
    # l / H = 0.1, 20 across: 2.3e-3, 1.0e-3 and 6.2e-4 at t = 0.0225, 0.1125, 0.225 s (the
    # issue's 2% is for 40 across, the slip-channels study; here twice the largest measured)
    e = errors("poiseuille", {"n_across": 20, "slip_length": 0.1 * H, "t_out": (0.0225, 0.1125, 0.225)}, tmp_path)
    assert np.all(e < 5e-3), e


def test_a_vanishing_slip_length_is_the_no_slip_wall(tmp_path):
    # l = 1e-9 H through the slip friction against Morris's no-slip series: the errors of the
    # no-slip wall (7.9e-5 at t = 1 s) within 1%
    no_slip = errors("poiseuille", {"n_across": 20}, tmp_path)
    tiny = errors("poiseuille", {"n_across": 20, "slip_length": 1e-9 * H}, tmp_path)
    assert np.allclose(tiny, no_slip, rtol=1e-2, atol=1e-6), (tiny, no_slip)


def test_free_slip_walls_drag_nothing(tmp_path):
    # l = inf: the top wall moves at U and the fluid between free-slip walls stays at rest
    # (|v_x| < 1e-4 U after one viscous time); a slip length of 100 H drags it to about U / 2
    p = get_scenario("couette").params
    U = p["wall_speed"].default
    res = run(get_scenario("couette"), {"n_across": 20, "slip_length": math.inf, "t_out": (1.0,)},
              out_dir=str(tmp_path), device="cpu", quiet=True, log=lambda *_: None)
    with h5py.File(res.path) as f:
        g = f["particles/all"]
        fluid = g["species/value"][-1] == 0
        assert np.max(np.abs(g["velocity/value"][-1][fluid, 0])) < 1e-4 * U
    with pytest.raises(ParameterError, match="slip_length = inf: Poiseuille flow between free-slip walls"):
        run(get_scenario("poiseuille"), {"slip_length": math.inf}, out_dir=str(tmp_path), device="cpu", quiet=True)


@pytest.mark.slow
def test_3d_slip_channel_gives_the_2d_profile(tmp_path):
    # l / H = 0.1, 10 across, steady: 3.5e-4 (3D) and 4.9e-4 (2D) against the profile (the issue's
    # bound is 1% at 20 across, the slip-channels study; here about six times the measured)
    slip = 0.1 * H
    e = errors("poiseuille", {"n_across": 10, "dim": 3, "slip_length": slip, "t_out": (steady_time(H, NU, slip),)},
               tmp_path)
    assert e[-1] < 2e-3, e


def bessel_j1(x):
    """J_1(x) by its power series (|x| < 4 here)."""
    return sum((-1) ** k * (x / 2) ** (2 * k + 1) / (math.factorial(k) * math.factorial(k + 1)) for k in range(12))


@pytest.mark.parametrize("slip, kR, expected", [(math.inf, 0.0, 1.0), (1.0, 1.8412, math.exp(-1.8412 ** 2 * 0.1))],
                         ids=["free-slip", "slip-R"])
def test_a_slip_wall_that_is_curved_keeps_its_curvature(tmp_path, slip, kR, expected):
    # a disc of fluid of radius R = 10 dx in a slip container, swirling as u_theta = J_1(k r) (k = 0:
    # rigid rotation, u_theta = Omega r) at Re = Omega R^2 / nu = 1: the Navier condition on the stress,
    # mu (du/dr - u / R) = -beta u, keeps rigid rotation at free slip (exactly) and, at l = R, makes
    # J_1(k r) with J_1'(kR) = 0 the slowest mode, decaying as exp(-nu k^2 t). The angular momentum at
    # t = 0.1 R^2 / nu: measured 0.879 (free slip, exact 1) and 0.638 (l = R, exact 0.712); a wall
    # that took l for the flux mu du/dn of the viscous term (no curvature, as at 60b1339) gives 0.624 at
    # free slip. The bounds, 15% and 12%, hold what is right so far: the rest is open (README, Navier slip)
    R, nu, omega = 1e-3, 1e-6, 1.0
    dx, side = R / 10, 2 * R + 8 * R / 10

    class Container(Shape):
        def distance(self, x):
            return R - np.linalg.norm(x[:, :2] - side / 2, axis=1)

    def swirl(x):
        r = x[:, :2] - side / 2
        radius = np.linalg.norm(r, axis=1)
        speed = omega * radius if kR == 0 else omega * R * bessel_j1(kR * radius / R) / bessel_j1(kR)
        return np.stack([-r[:, 1], r[:, 0], 0 * radius], axis=1) * (speed / np.maximum(radius, 1e-30))[:, None]

    def setup(p):
        domain = Domain(lo=(0, 0, 0), hi=(side, side, 0), periodic=(False, False, False))
        fluid = Fluid(dim=2, kernel="quintic", h=dx, dx=dx, rho0=1e3, sound_speed=omega * R / 0.1, v_max=omega * R,
                      phases=(Phase("fluid"), Phase("wall", solid=True)))
        bodies = (Body("container", Container(), slip=slip * R),)
        particles, filling = solid_and_fluid(bodies, domain, fluid, solid_phase=1)
        particles["v"][filling.fluid] = swirl(particles["x"][filling.fluid])
        model = Model(fluid=fluid, terms=fluid_terms(p, nu=nu) + [Walls(bodies=bodies)])
        return Setup(particles=particles, model=model, domain=domain, t_out=(0.1 * R * R / nu,))

    def analyse(p, frames):
        g = frames["particles/all"]
        fluid = g["body/value"][0] < 0
        r = g["position/value"][:, fluid, :2] - side / 2
        v = g["velocity/value"][:, fluid, :2]
        spin = np.sum(r[..., 0] * v[..., 1] - r[..., 1] * v[..., 0], axis=1)
        return {"angular_momentum_ratio": spin[-1] / spin[0]}

    res = run(Scenario("swirl", "", POISEUILLE.params, setup, analyse), {}, out_dir=str(tmp_path), device="cpu",
              quiet=True, log=lambda *_: None)
    ratio = res.results["angular_momentum_ratio"]
    assert abs(ratio / expected - 1) < (0.15 if kR == 0 else 0.12), f"angular momentum ratio {ratio:.4f}, exact {expected:.4f}"


def test_bad_slip_input_is_refused_naming_the_parameter(tmp_path):
    with pytest.raises(ParameterError, match=r"body 'floor': slip length -1e-05 m is not allowed: must be >= 0"):
        Body("floor", HalfSpace((0, 0, 0), (0, 1, 0)), slip=-1e-5)
    with pytest.raises(ParameterError, match=r"parameter 'slip_length' = -1e-05 \[m\] is not allowed: must be >= 0"):
        run(get_scenario("couette"), {"slip_length": -1e-5}, out_dir=str(tmp_path), device="cpu", quiet=True)
    dx = 1e-4
    domain = Domain(lo=(0, 0, 0), hi=(40 * dx, 40 * dx, 0), periodic=(True, True, False))
    fluid = Fluid(dim=2, kernel="quintic", h=dx, dx=dx, rho0=1e3, sound_speed=1.0, v_max=0.1,
                  phases=(Phase("fluid"), Phase("oil")))
    floor = Body("floor", Box((-1, 10 * dx, -1), (1, 18 * dx, 1)), slip=1e-5)
    with pytest.raises(ParameterError, match=r"solid_phase = 1: phase 'oil' is not solid; bodies \(and the slip "
                                             r"lengths of 'floor'\) belong to a phase with solid=True"):
        solid_and_fluid((floor,), domain, fluid, solid_phase=1)
    solid = Fluid(dim=2, kernel="quintic", h=dx, dx=dx, rho0=1e3, sound_speed=1.0, v_max=0.1,
                  phases=(Phase("fluid"), Phase("wall", solid=True)))
    plate = Body("plate", Box((-1, 10 * dx, -1), (1, 12 * dx, 1)), slip=1e-5)  # 2 dx: less than 2 r_c
    with pytest.raises(ParameterError, match=r"body 'plate' is thinner than the kernel support allows"):
        solid_and_fluid((plate,), domain, solid, solid_phase=1)
