"""The time-step schedule of a run: equal steps inside each output interval, none above the
stability limit, taken in chunks that end at every fault check, checkpoint and output time."""

import math

from warpsph.params import ParameterError

CHECK_EVERY = 50  # steps between host-side checks of the fault flag


def schedule(t_out, dt_max: float):
    """Equal steps inside each output interval, none above dt_max: [(t_start, dt, n_steps), ...]."""
    out, t = [], 0.0
    for t_next in t_out:
        n = max(1, math.ceil((t_next - t) / dt_max * (1 - 1e-12)))
        out.append((t, (t_next - t) / n, n))
        t = t_next
    return out


def step_chunks(plan, start_step: int, stop_step, checkpoint_every: int):
    """The steps of ``plan`` from ``start_step`` on, in chunks that end at every fault check
    (CHECK_EVERY), checkpoint and output time: yields (dt, first step, count, t after the chunk,
    whether an output interval ends with it), and None where ``stop_step`` stops the run early."""
    step = 0
    for t_start, dt, n in plan:
        k = 0
        while k < n:
            if step < start_step:  # a restart skips what the checkpoint already holds
                jump = min(n - k, start_step - step)
                step, k = step + jump, k + jump
                continue
            if stop_step is not None and step >= stop_step:
                yield None
                return
            count = min(n - k, CHECK_EVERY - step % CHECK_EVERY, checkpoint_every - step % checkpoint_every)
            if stop_step is not None:
                count = min(count, stop_step - step)
            yield dt, step, count, t_start + (k + count) * dt, k + count == n
            step, k = step + count, k + count


def choose_dt(setup) -> tuple:
    """(dt_max, name of the limit that sets it); a fixed dt above a limit is an error."""
    limits = setup.model.dt_limits()
    name = min(limits, key=limits.get)
    if setup.dt > 0:
        if setup.dt > limits[name]:
            raise ParameterError(f"parameter 'dt' = {setup.dt:g} s is above the {name} stability limit "
                                 f"{limits[name]:.4g} s; allowed: 0 < dt <= {limits[name]:.4g} s")
        return setup.dt, "fixed"
    return limits[name], name
