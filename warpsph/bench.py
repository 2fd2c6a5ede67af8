"""Benchmarks: time per step of a periodic fluid box, and the default Poiseuille run.

Speeds are measured here, never in tests. Absolute times mean something only on a GPU; on the
CPU (Warp runs each kernel on one thread) compare ratios measured in the same run.
"""

import time

import numpy as np
import warp as wp

from warpsph.run import run
from warpsph.scenario import Setup
from warpsph.scenarios import get_scenario
from warpsph.solver import Solver
from warpsph.state import ParticleState


def mean_neighbours(setup: Setup) -> float:
    """Mean number of neighbours within the support on the initial lattice (self excluded)."""
    x = setup.particles["x"]
    rc = setup.fluid.support
    dx = setup.fluid.dx
    k = int(np.ceil(rc / dx))
    offsets = np.array(np.meshgrid(*[np.arange(-k, k + 1)] * setup.fluid.dim, indexing="ij")).reshape(setup.fluid.dim, -1).T
    r = np.linalg.norm(offsets * dx, axis=1)
    return float(np.count_nonzero((r < rc) & (r > 0)))


def time_box(n_target: int, *, dim: int, device, steps: int, kernel: str = "quintic") -> dict:
    """Time ``steps`` steps of the periodic box with about n_target particles."""
    box = get_scenario("box")
    from warpsph.params import resolve

    p = resolve(box.params, {"dim": dim, "n_side": max(4, round(n_target ** (1.0 / dim))), "kernel": kernel})
    setup = box.setup(p)
    state = ParticleState.from_numpy(setup.particles, device)
    solver = Solver(state, setup.fluid, setup.domain, str(device))
    solver.calibrate_mass()
    dt = min(setup.fluid.dt_limits().values())
    solver.initialise(dt)
    for k in range(3):  # warm-up: compile and first launches
        solver.step(dt, k)
    wp.synchronize_device(device)
    t0 = time.perf_counter()
    for k in range(steps):
        solver.step(dt, k)
    wp.synchronize_device(device)
    elapsed = (time.perf_counter() - t0) / steps
    solver.check()
    nb = mean_neighbours(setup)
    n = state.count
    return {"dim": dim, "particles": n, "neighbours": nb, "s_per_step": elapsed,
            "ns_per_particle_step": elapsed / n * 1e9, "particle_steps_per_s": n / elapsed,
            "interactions_per_s": 2 * n * nb / elapsed}  # two neighbour passes per step


def bench(sizes, *, dim: int, device, steps: int, poiseuille: bool, log=print) -> list:
    """Print and return the box timings; optionally time the default 2D Poiseuille run to t = 1 s."""
    device = wp.get_device(device)
    log(f"device {device} ({device.name}); periodic {dim}D box, quintic kernel, support 3 dx")
    log(f"{'N':>10} {'nbrs':>6} {'ms/step':>10} {'ns/particle-step':>17} {'particle-steps/s':>17} {'interactions/s':>15}")
    rows = []
    for n in sizes:
        r = time_box(int(n), dim=dim, device=device, steps=steps)
        rows.append(r)
        log(f"{r['particles']:>10d} {r['neighbours']:>6.0f} {r['s_per_step'] * 1e3:>10.3f} "
            f"{r['ns_per_particle_step']:>17.1f} {r['particle_steps_per_s']:>17.3e} {r['interactions_per_s']:>15.3e}")
    if poiseuille:
        import tempfile

        with tempfile.TemporaryDirectory() as out:
            res = run(get_scenario("poiseuille"), {}, out_dir=out, device=str(device), quiet=True, log=lambda *_: None)
        log(f"default 2D Poiseuille to t = 1 s: {res.steps} steps in {res.wall_time:.2f} s "
            f"(steady-state L2 error {res.results['l2_error'][-1]:.2e})")
    return rows
