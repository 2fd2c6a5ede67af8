"""Motion (issue 43): a particle whose dt |v| is below half an ulp of its coordinate still moves (the
compensated drift, kernels.integrate.move)."""

import dataclasses

import numpy as np

from warpsph.domain import Domain
from warpsph.model import Model
from warpsph.params import resolve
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
