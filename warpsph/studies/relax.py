"""Runs that relax towards a state and are measured along the way.

The drops use kinematic viscosity 1e-7 m^2/s (Ohnesorge number ~0.1): a particle lattice at rest
creeps towards the capillary equilibrium (its shear stresses relax only by rearrangement), ten
times faster per step than at 1e-6, and the time step is set by the sound speed either way.
"""

import math
import time

from warpsph.run import solver_for
from warpsph.solver import InstabilityError

NU = 1e-7  # m^2/s, see the module docstring


def relax(name: str, overrides: dict, device: str, steps: int, samples: int, measure, dt_factor: float = 1.0,
          max_wall_s: float = math.inf):
    """Run scenario ``name`` (with viscosity NU unless ``overrides`` say otherwise) for ``steps``
    steps of dt_factor x the stability limit, calling ``measure(solver, params)`` ``samples`` times
    at even intervals, or until ``max_wall_s`` seconds have passed. Returns a dict of the samples,
    the wall-clock time [s] and, if the run went unstable or ran out of time, the message why."""
    if steps < samples:
        raise ValueError(f"steps = {steps}: a run of {samples} samples needs at least {samples} steps")
    solver, p, setup = solver_for(name, {"nu": NU, **overrides}, device)
    dt = dt_factor * min(setup.model.dt_limits().values())
    solver.initialise(dt)
    every, step, values, failure = steps // samples, 0, [], ""
    t0 = time.perf_counter()
    while len(values) < samples:
        if time.perf_counter() - t0 > max_wall_s:
            failure = f"stopped at the wall-clock limit of {max_wall_s:g} s after {step} steps"
            break
        sample_at = (len(values) + 1) * every
        try:
            count = min(solver.list_schedule(dt)[0], sample_at - step)
            solver.advance(dt, step, count)
            step += count
            if step == sample_at:
                solver.check()
                values.append(measure(solver, p))
        except (InstabilityError, ValueError) as err:
            failure = str(err)
            break
    return {"values": values, "steps": [(k + 1) * every for k in range(len(values))], "dt": dt,
            "wall_s": time.perf_counter() - t0, "failure": failure, "particles": solver.state.count}
