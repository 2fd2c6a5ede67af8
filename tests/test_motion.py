"""Motion (issue 43): a particle whose dt |v| is below half an ulp of its coordinate still moves (the
compensated drift, kernels.integrate.move); a wall whose surface slides along itself drives the
fluid as a moving wall does, and the fluid beside it is at kB T in its own frame; bad surface
motions are refused."""

import dataclasses

import numpy as np
import pytest

from warpsph.domain import Domain
from warpsph.geometry import Ball, Body, Box, fill
from warpsph.model import Model
from warpsph.params import ParameterError, resolve
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.solver import Solver
from warpsph.state import State

ULP_ONE = float(np.spacing(np.float32(1.0)))  # 2^-23: the spacing of float32 coordinates in [1, 2) m


def test_a_box_in_slow_uniform_motion_moves_by_u_t():
    # a periodic box at [1, 1 + L) m moving at u with u dt = 0.1 ulp(1.0): a plain float32 drift
    # x + u dt rounds back to x at every step and no particle moves; the compensated drift keeps
    # what the rounding drops, so that after 10,000 steps (1000 ulp) each particle is within half
    # an ulp (0.05%) of u t. The sound speed is 10 u, so that the lattice's rounding-level pressure
    # forces change u by about 1e-6 of itself over the run.
    box = get_scenario("box")
    dt, steps = 1e-3, 10_000
    u = 0.1 * ULP_ONE / dt
    p = resolve(box.params, {"n_side": 16, "dx": 1e-3, "v_rms": 0.0, "mach": 0.1, "dt": dt})
    setup = box.setup(p)
    side = p["n_side"] * p["dx"]
    x = np.asarray(setup.particles["x"], dtype=np.float64) + [1.0, 1.0, 0.0]
    v = np.zeros_like(x)
    v[:, 0] = u
    fluid = dataclasses.replace(setup.model.fluid, v_max=u, sound_speed=u / p["mach"])
    model = Model(fluid=fluid, terms=setup.model.terms)
    domain = Domain(lo=(1.0, 1.0, 0.0), hi=(1.0 + side, 1.0 + side, 0.0), periodic=(True, True, False))
    solver = Solver(model=model, state=State.from_numpy(model.fields, {"x": x, "v": v}, "cpu"), domain=domain,
                    device="cpu")
    solver.calibrate(solver.lattice_calibration())
    x0 = solver.state.x.numpy()[np.argsort(solver.state.pid.numpy())].astype(np.float64)
    solver.initialise(dt)
    solver.advance(dt, 0, steps)
    s = solver.state
    order = np.argsort(s.pid.numpy())
    moved = s.x.numpy()[order].astype(np.float64) - x0
    moved[:, :2] -= side * np.round(moved[:, :2] / side)  # unwrapped (the run moves 1.2e-4 m, the box is 0.016 m)
    error = np.abs(moved[:, 0] / (u * steps * dt) - 1.0)
    print(f"\nu dt = {u * dt / ULP_ONE:.2f} ulp(1): displacement / (u t) - 1 over {len(error)} particles: "
          f"largest {error.max():.2e}; largest |dy| {np.abs(moved[:, 1]).max():.1e} m")
    assert error.max() < 1e-3
    assert np.abs(moved[:, 1]).max() < 0.5 * ULP_ONE


def test_a_wall_sliding_along_itself_drives_couette_flow(tmp_path):
    # the top wall's surface slides at U while its particles stay: the start-up series as the moving
    # wall gives it (at 40 across, largest relative L2 error 1.0e-3 either way, steady 5.9e-6 sliding
    # and 2.5e-6 moving)
    res = run(get_scenario("couette"), {"top_wall": "slides", "n_across": 20}, out_dir=str(tmp_path), device="cpu",
              quiet=True, log=lambda *_: None)
    assert res.checks and res.passed, res.checks


def test_the_fluid_beside_a_sliding_wall_is_at_kT_in_its_own_frame(tmp_path):
    # thermal_channel with the top wall's surface sliding at the thermal speed sqrt(kT / m), the
    # fluid in the steady shear U y / L: m <(v - U y / L)^2> / kT within 3% in each of the first
    # three layers at both walls and in the bulk (measured 0.988 ... 1.009). A wall whose surface
    # velocity the friction did not see drags the top layers to 1.87, 1.75, 1.71
    dx = 1e-3 / 20
    v_th = (4.11e-21 / (1e3 * dx ** 2)) ** 0.5
    res = run(get_scenario("thermal_channel"), {"wall_speed": v_th}, out_dir=str(tmp_path), device="cpu", quiet=True,
              log=lambda *_: None)
    top = res.results["top_temperature"]
    print(f"\nsliding at {v_th:.3g} m/s, the top wall's first three layers: {top.round(4).tolist()}")
    assert res.checks and res.passed, res.checks


@pytest.mark.parametrize("body, message", [
    (lambda: Body("b", Ball((0.0, 0.0, 0.0), 1e-3), velocity=(1e-3, 0.0, 0.0), spin=(0.0, 0.0, 1.0)),
     r"body 'b': a spinning body stays in place"),
    (lambda: Body("b", Ball((0.0, 0.0, 0.0), 1e-3), slide=(1.0, float("nan"), 0.0)),
     r"body 'b': its slide at t = 0 s is \[1.0, nan, 0.0\]; allowed: three finite numbers \[m/s\]"),
])
def test_bad_surface_motion_is_refused(body, message):
    with pytest.raises(ParameterError, match=message):
        body()


def test_a_body_that_is_not_of_revolution_cannot_spin_in_place():
    square = Body("square", Box((0.4e-3, 0.4e-3, -1.0), (0.6e-3, 0.6e-3, 1.0)), spin=(0.0, 0.0, 1.0),
                  centre=(0.5e-3, 0.5e-3, 0.0))
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(1e-3, 1e-3, 0.0), periodic=(True, True, False))
    with pytest.raises(ParameterError, match=r"body 'square': spinning at .* its surface would move across itself"):
        fill((square,), domain, 2.5e-5, 2, 7.5e-5)


@pytest.mark.slow
@pytest.mark.parametrize("form, turning, torque_passes", [("central", "outer", True), ("morris", "inner", False)])
def test_the_torque_of_a_turning_cylinder_needs_the_central_form(tmp_path, form, turning, torque_passes):
    # circular Couette flow at 10 rings across (bounds 4% and 8%): the profile passes in either form,
    # the torque on the inner cylinder only in the central one; Morris's traction mu (n . grad) v
    # gives about 5/8 of it when the inner cylinder turns (measured 0.59), the exact one when the outer does
    res = run(get_scenario("taylor_couette"), {"viscous_form": form, "turning": turning}, out_dir=str(tmp_path),
              device="cpu", quiet=True, log=lambda *_: None)
    profile, torque = res.checks
    print(f"\n{form}, {turning} turning: profile {profile.value:.4f}, |torque / exact - 1| {torque.value:.4f}")
    assert profile.passed and torque.passed == torque_passes, res.checks


def test_the_central_form_is_refused_at_a_navier_wall(tmp_path):
    with pytest.raises(ParameterError, match=r"viscous_form = 'central' with a Navier slip length .* not allowed"):
        run(get_scenario("thermal_channel"), {"viscous_form": "central", "slip_length": 1e-4}, out_dir=str(tmp_path),
            device="cpu", quiet=True, log=lambda *_: None)
