"""Solids of any shape (warpsph.geometry, warpsph.terms.walls): the geometry layer, no-slip on
walls off the lattice and curved, moving bodies, forces on bodies, and bad input (the cylinder
array's Stokes drag and the force on its body: tests/test_defaults.py, on the scene's default run)."""

import math

import h5py
import numpy as np
import pytest

from warpsph.domain import Domain
from warpsph.geometry import Ball, Body, Box, HalfSpace, Shape, fill, solid_from_image
from warpsph.model import Model
from warpsph.params import ParameterError, resolve
from warpsph.run import run
from warpsph.scenario import Scenario, Setup, solid_and_fluid
from warpsph.scenarios import get_scenario
from warpsph.scenarios.channel import COUETTE, POISEUILLE, poiseuille_setup
from warpsph.terms.walls import Walls


def quiet_run(scenario, overrides, tmp_path, **kw):
    return run(scenario, overrides, out_dir=str(tmp_path), device="cpu", quiet=True, log=lambda *_: None, **kw)


def test_fill_represents_a_disc_and_its_image():
    # a disc of radius 10 dx in a periodic cell of 50 dx: the fluid particles' porosity within
    # 0.1% of 1 - pi a^2 / L^2, the sampled geometric one within 0.01%; drawn as an image of 4
    # pixels per dx, the same particles, depths within 0.05 dx on average, normals within 3 deg
    L, a, dx = 0.1, 0.02, 0.002
    domain = Domain(lo=(0, 0, 0), hi=(L, L, 0), periodic=(True, True, False))
    exact = 1 - math.pi * a * a / L ** 2
    f = fill([Body("disc", Ball((L / 2, L / 2, 0), a))], domain, dx, 2, 3 * dx)
    assert abs(f.porosity / exact - 1) < 1e-3 and abs(f.geometric_porosity / exact - 1) < 1e-4
    solid = f.body >= 0
    assert np.all(f.depth[solid] >= 0) and np.all(f.depth[solid] < 3 * dx)
    n = 200
    centres = (np.arange(n) + 0.5) * L / n
    image = (centres[:, None] - L / 2) ** 2 + (centres[None, :] - L / 2) ** 2 < a * a  # [ix, iy]
    g = fill([Body("disc", solid_from_image(image, domain, dx, 2))], domain, dx, 2, 3 * dx)
    assert np.array_equal(g.x, f.x) and np.array_equal(g.body, f.body)
    assert abs(np.mean(g.depth[solid] - f.depth[solid])) < 0.05 * dx
    angle = np.degrees(np.arccos(np.clip(np.sum(g.normal[solid] * f.normal[solid], axis=1), -1, 1)))
    assert np.sqrt(np.mean(angle ** 2)) < 3.0


def test_bad_geometry_is_refused_naming_the_body():
    domain = Domain(lo=(0, 0, 0), hi=(0.01, 0.01, 0), periodic=(True, True, False))
    dx = 2e-4
    with pytest.raises(ParameterError, match=r"the bodies \['everything'\] leave no fluid"):
        fill([Body("everything", Box((-1, -1, -1), (1, 1, 1)))], domain, dx, 2, 3 * dx)
    plate = Box((-1, 0.005 - 2 * dx, -1), (1, 0.005 + 2 * dx, 1))  # 4 dx thick, fluid on both sides
    with pytest.raises(ParameterError, match=r"body 'plate' is thinner than the kernel support allows"):
        fill([Body("plate", plate)], domain, dx, 2, 3 * dx)
    fill([Body("plate", Box((-1, 0.005 - 3 * dx, -1), (1, 0.005 + 3 * dx, 1)))], domain, dx, 2, 3 * dx)  # 2 r_c: fine
    walled = Domain(lo=(0, 0, 0), hi=(0.01, 0.01, 0), periodic=(True, False, False))
    with pytest.raises(ParameterError, match=r"within the kernel support .* non-periodic y faces"):
        fill([Body("floor", HalfSpace((0, 2 * dx, 0), (0, 1, 0)))], walled, dx, 2, 3 * dx)


@pytest.mark.parametrize("image, message", [
    (np.linspace(0, 1, 200 * 200).reshape(200, 200), r"a binary image \(two values\)"),
    (np.zeros((200, 100), dtype=bool), r"do not match the domain"),
    (np.zeros((100, 100, 100), dtype=bool), r"it has 3 axes"),
    (np.pad(np.ones((20, 20), dtype=bool), 30), r"2 pixels per particle spacing .* at least 4"),
])
def test_bad_images_are_refused(image, message):
    domain = Domain(lo=(0, 0, 0), hi=(0.01, 0.01, 0), periodic=(True, True, False))
    with pytest.raises(ParameterError, match=message):
        solid_from_image(image, domain, 2.5e-4, 2)


def test_a_velocity_function_that_is_not_finite_names_the_body(tmp_path):
    def setup(p):
        s = poiseuille_setup(p)
        walls = s.model.term("walls")
        top = Body("top", walls.bodies[1].shape, velocity=lambda t: (np.nan if t > 0.01 else 0.0, 0.0, 0.0))
        terms = [t if t.name != "walls" else Walls(bodies=(walls.bodies[0], top)) for t in s.model.terms]
        s.model = Model(fluid=s.model.fluid, terms=terms)
        return s

    sc = Scenario("bad_velocity", "", POISEUILLE.params, setup)
    with pytest.raises(ParameterError, match=r"body 'top': its velocity at t = [\d.e-]+ s is \[nan, 0.0, 0.0\]"):
        quiet_run(sc, {"n_across": 10, "t_out": "0.02"}, tmp_path)


def shifted_channel(shift: float):
    """Poiseuille with both walls moved by ``shift`` dx off the lattice: the first fluid layer
    sits (1/2 - shift) dx from the bottom wall."""
    def setup(p):
        s = poiseuille_setup(p)
        dx, L = p["width"] / p["n_across"], p["width"]
        bodies = (Body("bottom", HalfSpace((0, shift * dx, 0), (0, 1, 0))),
                  Body("top", HalfSpace((0, L + shift * dx, 0), (0, -1, 0))))
        d = s.domain
        domain = Domain(lo=d.lo, hi=(d.hi[0], d.hi[1] + dx, d.hi[2]), periodic=d.periodic)
        particles, _ = solid_and_fluid(bodies, domain, s.model.fluid, solid_phase=1)
        terms = [t if t.name != "walls" else Walls(bodies=bodies) for t in s.model.terms]
        return Setup(particles=particles, model=Model(fluid=s.model.fluid, terms=terms), domain=domain,
                     t_out=s.t_out, dt=s.dt)

    def analyse(p, frames):
        from warpsph.analytic import poiseuille_startup, relative_l2

        g = frames["particles/all"]
        fluid = g["body/value"][-1] < 0
        y = g["position/value"][-1][fluid, 1] - shift * p["width"] / p["n_across"]
        exact = poiseuille_startup(y, g["position/time"][-1], force=p["force"], nu=p["nu"], width=p["width"])
        return {"l2_error": relative_l2(g["velocity/value"][-1][fluid, 0], exact)}

    return Scenario("shifted_channel", "", POISEUILLE.params, setup, analyse)


def test_no_slip_is_exact_off_the_lattice(tmp_path):
    # the steady Poiseuille profile with the walls a quarter spacing off the lattice, 20 across:
    # 8.2e-5 relative L2 error, as on the lattice (7.9e-5); a ghost whose fluid-wall distance is
    # clamped at dx/2 (the flat walls' treatment before the solids issue) gives 2.2e-2
    res = quiet_run(shifted_channel(0.25), {"n_across": 20, "t_out": "1.0"}, tmp_path)
    assert res.results["l2_error"] < 2e-4


@pytest.mark.slow
# (the slipping pipe, l = 0.1 R at R = 12 dx, 62 s, was here too: the slip-cylinders study keeps
# the curved Navier walls; CI's time limit took it out of the tests)
@pytest.mark.parametrize("slip, n_R", [(0.0, 8)], ids=["no-slip"])
def test_a_curved_wall_hagen_poiseuille(tmp_path, slip, n_R):
    # steady flow along a pipe of radius R = n_R dx (3D, a concave wall cut across the lattice)
    # against u = F (R^2 - r^2 + 2 R l) / (4 nu), l the slip length (Navier walls,
    # warpsph.terms.navier_slip): at l = 0 and R = 8 dx 0.49% relative L2 error, the flow rate
    # +0.48%; at l = 0.1 R, 0.52% and -0.8% at R = 12 dx (2.8% and +4.0% at 8 dx: the Robin
    # extrapolation along each solid particle's tangent plane misses the wall's curvature)
    R, nu, F = 1e-3, 1e-6, 1e-4
    l = slip * R
    dx = R / n_R
    side, length = 2 * (n_R + 3) * dx, 8 * dx

    class OutsidePipe(Shape):
        def distance(self, x):
            return R - np.linalg.norm(x[:, :2] - side / 2, axis=1)

    def setup(p):
        from warpsph.model import Fluid, Phase
        from warpsph.terms.common import fluid_terms
        from warpsph.terms.body_force import BodyForce

        domain = Domain(lo=(0, 0, 0), hi=(side, side, length), periodic=(False, False, True))
        v_max = F * R * (R + 2 * l) / (4 * nu)
        fluid = Fluid(dim=3, kernel="quintic", h=dx, dx=dx, rho0=1e3, sound_speed=v_max / 0.1, v_max=v_max,
                      phases=(Phase("fluid"), Phase("wall", solid=True)))
        bodies = (Body("pipe", OutsidePipe(), slip=l),)
        particles, _ = solid_and_fluid(bodies, domain, fluid, solid_phase=1)
        model = Model(fluid=fluid, terms=fluid_terms(p, nu=nu) + [Walls(bodies=bodies), BodyForce(g=(0, 0, F))])
        return Setup(particles=particles, model=model, domain=domain, t_out=(1.5 * R * R / nu,))

    def analyse(p, frames):
        g = frames["particles/all"]
        fluid = g["body/value"][-1] < 0
        x, v = g["position/value"][-1][fluid], g["velocity/value"][-1][fluid, 2]
        exact = F / (4 * nu) * (R * R + 2 * R * l - np.sum((x[:, :2] - side / 2) ** 2, axis=1))
        flux = np.sum(v / g["number_density/value"][-1][fluid]) / length
        return {"l2_error": np.linalg.norm(v - exact) / np.linalg.norm(exact),
                "flux_ratio": flux / (math.pi * F * R ** 3 * (R + 4 * l) / (8 * nu))}

    res = quiet_run(Scenario("pipe", "", POISEUILLE.params, setup, analyse), {"dim": 3}, tmp_path)
    assert res.results["l2_error"] < 1e-2 and abs(res.results["flux_ratio"] - 1) < 1e-2


@pytest.mark.slow
def test_galilean_invariance_with_moving_cylinders(tmp_path):
    # the start-up at 20 per diameter to t = 600 s, fixed and with cylinders and fluid moving at
    # V = 8e-6 m/s (2 U) along y: the superficial velocity along x and the drag agree to 1%
    fixed = quiet_run(get_scenario("cylinder_array"), {"t_end": 600.0, "frames": 10, "mach": 0.1},
                      tmp_path / "fixed").results
    moving = quiet_run(get_scenario("cylinder_array"), {"t_end": 600.0, "frames": 10, "mach": 0.1, "speed": 8e-6},
                       tmp_path / "moving").results
    assert np.allclose(moving["superficial_velocity"][1:], fixed["superficial_velocity"][1:], rtol=1e-2)
    assert abs(moving["drag_over_rho_F_V"] / fixed["drag_over_rho_F_V"] - 1) < 1e-2
    with h5py.File(tmp_path / "moving" / "cylinder_array.h5") as f:
        g = f["particles/all"]
        solid = g["body/value"][0] >= 0
        dy = g["position/value"][-1][solid, 1] - g["position/value"][0][solid, 1]
        dy -= np.round(dy / 0.1) * 0.1
        # the bodies' particles moved with the body, to the rounding of float32 x (2.4e-4 after 1200 steps of 4e-6 m)
        assert np.allclose(dy, 8e-6 * 600.0, rtol=1e-3)


def test_a_body_moving_by_a_function_of_time(tmp_path):
    # Couette whose top wall's velocity is given as a function: constant, the same run as the
    # constant velocity to float32 rounding; accelerating, v = a t, its particles cover a t^2 / 2
    def couette_with(velocity):
        def setup(p):
            s = COUETTE.setup(p)
            walls = s.model.term("walls")
            top = Body("top", walls.bodies[1].shape, velocity=velocity)
            s.model = Model(fluid=s.model.fluid, terms=[t if t.name != "walls" else
                                                        Walls(bodies=(walls.bodies[0], top)) for t in s.model.terms])
            return s

        return Scenario("couette_fn", "", COUETTE.params, setup, COUETTE.analyse)

    over = {"n_across": 10, "t_out": "0.05"}
    v0 = COUETTE.params["wall_speed"].default
    constant = quiet_run(COUETTE, over, tmp_path / "constant")
    function = quiet_run(couette_with(lambda t: (v0, 0.0, 0.0)), over, tmp_path / "function")
    assert np.allclose(function.results["l2_error"], constant.results["l2_error"], rtol=1e-5)
    accelerating = quiet_run(couette_with(lambda t: (v0 * t / 0.05, 0.0, 0.0)), over, tmp_path / "accelerating")
    with h5py.File(accelerating.path) as f:
        g = f["particles/all"]
        top = g["body/value"][0] == 1
        dx = g["position/value"][-1][top, 0] - g["position/value"][0][top, 0]
        period = f["particles/all/box/edges/value"][0][0]
        dx -= np.round(dx / period) * period
        assert np.allclose(dx, v0 * 0.05 / 2, rtol=1e-3)


def test_transport_velocity_refuses_thermal_noise():
    sc = get_scenario("cylinder_array")
    with pytest.raises(ParameterError, match="transport velocity .* cannot run with kT > 0"):
        sc.setup(resolve(sc.params, {"kT": "4.11e-21"}))
