"""Running a scenario: output frames, checkpoints, restart; on one device, over the MPI ranks of a
communicator (one slab each), or as the members of a batched ensemble on one device
(``run_batch``), with the same loop. The time-step schedule is warpsph.schedule's; the progress
line, the compile notice and Ctrl-C are warpsph.progress's."""

import json
import os
import time as wallclock

import numpy as np
import warp as wp

from warpsph import __version__, memory
from warpsph.io import read_checkpoint
from warpsph.kernels.smoothing import get_kernel
from warpsph.members import batch
from warpsph.model import CORE_FIELDS
from warpsph.output import RunFiles, RunResult, checks_of
from warpsph.params import ParameterError, resolve
from warpsph.progress import CompileNotice, Interrupted, Progress, StopRequest
from warpsph.schedule import choose_dt, schedule, step_chunks
from warpsph.solver import SKIN, InstabilityError, Solver
from warpsph.startup import start
from warpsph.state import State

def check_initial_state(particles: dict):
    """Non-finite initial positions or velocities, or a concentration outside [0, 1], are bad input."""
    for name in ("x", "v"):
        if name not in particles:
            continue
        bad = np.nonzero(~np.all(np.isfinite(np.asarray(particles[name], dtype=np.float64)), axis=1))[0]
        if len(bad):
            raise ParameterError(f"initial state: particle {bad[0]} has a non-finite {name}")
    if "conc" in particles:
        c = np.asarray(particles["conc"], dtype=np.float64)
        bad = np.nonzero(~((c >= 0.0) & (c <= 1.0)))[0]
        if len(bad):
            raise ParameterError(f"initial state: particle {bad[0]} has concentration {c[bad[0]]:g}; allowed: 0 <= C <= 1")


def stored_fields(model, names) -> list:
    """The model's output fields that each frame stores: those whose output names are in ``names``
    (Setup.frame_fields, which must hold the position: the XDMF index, ``info`` and ``render``
    read it), or all of them where ``names`` is None."""
    fields = [f for f in model.fields if f.output]
    if names is None:
        return fields
    unknown = sorted(set(names) - {f.output for f in fields})
    if unknown or "position" not in names:
        wrong = f"{unknown} are not output fields of the model; " if unknown else ""
        raise ParameterError(f"frame_fields {sorted(names)}: {wrong}allowed are {', '.join(f.output for f in fields)}, "
                             "position among them")
    return [f for f in fields if f.output in names]


def solver_for(scenario, overrides=None, device="cpu", **options) -> tuple:
    """(solver, parameters, set-up) of ``scenario`` (a Scenario or its name) with parameter
    ``overrides`` on one device, calibrated on its initial lattice; the forces are not yet
    initialised (``Solver.initialise``). ``options`` go to the Solver."""
    from warpsph.scenarios import get_scenario

    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    p = resolve(sc.params, overrides)
    setup = sc.setup(p)
    solver = Solver(model=setup.model, state=State.from_numpy(setup.model.fields, setup.particles, device),
                    domain=setup.domain, device=device, **options)
    solver.calibrate(solver.lattice_calibration(), setup.density)
    return solver, p, setup


def check_search(search: str, ranks: int):
    """The list-free search runs on one device."""
    if search == "cells" and ranks > 1:
        raise ParameterError(f"--search cells runs on one device; over {ranks} MPI slabs the passes walk "
                             "lists (--search lists)")


def earlier_results(name: str, dirs, restart) -> list:
    """The files in ``dirs`` of an earlier run of scenario ``name`` that a run would replace: its
    complete result, and unless it continues it (``restart``) its stopped one and checkpoint."""
    kinds = ("h5",) if restart else ("h5", "h5.part", "checkpoint.h5")
    return [path for d in dirs for path in (os.path.join(d, f"{name}.{k}") for k in kinds) if os.path.exists(path)]


def lower_estimate(scenario, params: dict, members: int, search: str) -> memory.Estimate:
    """Less than a run of ``scenario`` needs, from its parameters alone (before its set-up is
    built; ``Scenario.count``, with the parameters of warpsph.terms.common.COMMON): the core
    fields, x and v in the set-up, two frames."""
    count = scenario.count(params) * members
    radius = get_kernel(params["kernel"]).support(params["h_over_dx"]) * (1 + SKIN)
    return memory.estimate(count=count, dim=params["dim"], radius=radius, fields=CORE_FIELDS, frames=2,
                           stored=sum(memory.field_bytes(f, params["dim"]) for f in CORE_FIELDS if f.output),
                           setup_bytes=48 * count, search=search)


def memory_estimate(setup, search: str) -> memory.Estimate:
    """What a run of ``setup`` needs (warpsph.memory.estimate)."""
    model, fluid = setup.model, setup.model.fluid
    stored = sum(memory.field_bytes(f, fluid.dim) for f in stored_fields(model, setup.frame_fields))
    return memory.estimate(count=len(setup.particles["x"]), dim=fluid.dim, radius=fluid.support * (1 + SKIN) / fluid.dx,
                           fields=model.fields, frames=len(setup.t_out) + 1, stored=stored,
                           setup_bytes=sum(np.asarray(a).nbytes for a in setup.particles.values()), search=search)


def run(scenario, overrides=None, *, out_dir="runs", device=None, restart=None, stop_step=None,
        checkpoint_every=1000, quiet=False, log=print, comm=None, split_axis=None, search="lists",
        overwrite=True) -> RunResult:
    """Run ``scenario`` (a Scenario or its name) with parameter ``overrides`` (strings or values),
    on ``device`` or, with an MPI ``comm``, over its ranks (``split_axis`` 0, 1, 2 or None for the
    longest axis). The result holds the scenario's Checks of its results (``RunResult.passed``).

    Writes ``out_dir/<name>.h5`` (H5MD) and ``out_dir/<name>.checkpoint.h5`` (rank 0). ``restart``
    continues from a checkpoint; ``stop_step`` stops early (the file stays ``.part``, as after a
    crash). ``search``: the neighbour search, "lists" or "cells" (warpsph.solver.Solver; the same
    numbers bit for bit). Every rank returns; only rank 0's result holds ``final`` and ``results``.

    Before any work, the parameters and options are checked, and the memory the run needs against
    its device's free memory (warpsph.memory). ``overwrite`` False: the files of an earlier run in
    ``out_dir`` are an error (``warpsph run`` without ``--overwrite``); a ``restart`` whose
    ``out_dir`` lacks the stopped run's file takes a copy of the one beside the checkpoint. Ctrl-C
    stops a run on one device at the end of its chunk of steps, as ``stop_step`` would, and raises
    Interrupted.
    """
    return advance_runs(scenario, overrides, None, out_dir=out_dir, device=device, restart=restart,
                        stop_step=stop_step, checkpoint_every=checkpoint_every, quiet=quiet, log=log, comm=comm,
                        split_axis=split_axis, search=search, overwrite=overwrite)[0]


def run_batch(scenario, overrides, seeds, *, out_dir="runs", device=None, first: int = 0, quiet=False,
              log=print, search="lists", overwrite=True) -> list:
    """The members of an ensemble, runs of ``scenario`` with ``overrides`` and each seed of
    ``seeds``, advanced together in the same launches on one device (a batched model). Member k
    writes what its run alone would, in ``out_dir/realisation_<first + k>``, with the same numbers
    bit for bit on the same device; returns their RunResults."""
    return advance_runs(scenario, overrides, list(seeds), out_dir=out_dir, device=device, first=first, quiet=quiet,
                        log=log, search=search, overwrite=overwrite)


def advance_runs(scenario, overrides, seeds, *, out_dir, device, first=0, restart=None, stop_step=None,
                 checkpoint_every=1000, quiet=False, log=print, comm=None, split_axis=None, search="lists",
                 overwrite=True) -> list:
    """``run`` (``seeds`` None: one run, its output in ``out_dir``) or ``run_batch`` (the members
    of ``seeds``, one device): one loop for both. The checks before any work, the set-up, the
    solver, the files (warpsph.output.RunFiles), the steps, the end."""
    if isinstance(scenario, str):
        from warpsph.scenarios import get_scenario

        scenario = get_scenario(scenario)
    rank = 0 if comm is None else comm.Get_rank()
    log = log if rank == 0 else (lambda *_: None)
    params = resolve(scenario.params, overrides)
    check_search(search, 1 if comm is None else comm.Get_size())
    for option, value in (("checkpoint_every", checkpoint_every), ("stop_step", stop_step)):
        if value is not None and not (isinstance(value, int) and value >= 1):
            raise ParameterError(f"{option} = {value!r}: allowed: an integer >= 1")
    dirs = [out_dir] if seeds is None else [os.path.join(out_dir, f"realisation_{first + k}")
                                            for k in range(len(seeds))]
    refuse_earlier(scenario.name, dirs, out_dir, restart, overwrite, comm)
    if scenario.runner is not None:
        return run_own_runner(scenario, params, seeds, comm, out_dir=out_dir, device=device, log=log)
    checkpoint, start_step, stopped_elsewhere = restart_of(restart, params, out_dir, scenario.name)
    what = scenario.name + (" with " + ", ".join(f"{k} = {v}" for k, v in overrides.items()) if overrides else "")
    members = 1 if seeds is None else len(seeds)
    if comm is None and scenario.count is not None:  # before the set-up's arrays are made
        memory.check(lower_estimate(scenario, params, members, search), device, what)
    setup, member_params = set_up(scenario, params, overrides, seeds)
    if comm is None:
        memory.check(memory_estimate(setup, search), device, what)
    dt_max, limit = choose_dt(setup)
    plan = schedule(setup.t_out, dt_max)
    model = setup.model
    primary = [f.name for f in model.fields if f.primary]
    if checkpoint is not None and sorted(checkpoint) != sorted(primary):
        raise ParameterError(f"restart: the checkpoint holds the fields {sorted(checkpoint)}; this model's are "
                             f"{sorted(primary)}")
    notice = CompileNotice(log, device or str(wp.get_device()))
    solver = start(setup, device, comm=comm, split_axis=split_axis, checkpoint=checkpoint, search=search)
    meta = run_meta(scenario, params, setup, solver, comm)
    log(announcement(scenario, setup, solver, comm, plan, dt_max, limit, members))
    files = RunFiles(scenario, setup, solver, dirs, member_params, meta, rank=rank, outputs=stored_fields(
        model, setup.frame_fields), primary=primary)
    files.prepare(overwrite, stopped_elsewhere)
    if restart is None:
        solver.initialise(plan[0][1])
        start_step = 0
    else:
        solver.derive_state()
    files.open(resume=restart is not None, start_step=start_step)
    notice.stop()
    progress = Progress(sum(n for _, _, n in plan), len(setup.particles["x"]), quiet or rank != 0)
    t0 = wallclock.perf_counter()
    stop = StopRequest() if comm is None else None  # Ctrl-C: over MPI ranks, mpirun's own handling
    try:
        step, t, stopped = take_steps(solver, files, progress, stop, plan, start_step, stop_step, checkpoint_every)
        if stopped:
            solver.check()
            results = files.stop(step, t, wallclock.perf_counter() - t0)
            if stop is not None and stop.requested:
                raise Interrupted(results)
            return results
    except InstabilityError as exc:
        raise InstabilityError(f"{exc}; last good checkpoint: {files.unstable(exc)}") from None
    finally:
        if stop is not None:
            stop.restore()
    progress.done()
    wall = wallclock.perf_counter() - t0
    results = files.finish(step, t, wall, start_step, migrated=solver.decomposition.migrations() if comm is not None else None)
    taken = step - start_step
    log(f"{scenario.name}: {taken} steps"
        + (f" (steps {start_step} to {step}, from the checkpoint)" if start_step else "")
        + f" in {wall:.2f} s ({taken * len(setup.particles['x']) / max(wall, 1e-9):.3g} particle-steps/s)"
        + (f", {solver.decomposition.migrations()} particle migrations" if comm is not None else ""))
    return results


def take_steps(solver, files, progress, stop, plan, start_step: int, stop_step, checkpoint_every: int) -> tuple:
    """The steps of ``plan`` from ``start_step``, chunk by chunk (schedule.step_chunks), each
    checked before its output: (the last step, its time, whether ``stop_step`` or Ctrl-C stopped
    the run before the end of the schedule)."""
    step, t = start_step, 0.0
    for chunk in step_chunks(plan, start_step, stop_step, checkpoint_every):
        if chunk is None:
            return step, t, True
        dt, first, n, t, interval_end = chunk
        solver.advance(dt, first, n, time=t - n * dt)
        step = first + n
        solver.check()  # before any output, so that no file holds a broken state
        if step % checkpoint_every == 0:
            files.checkpoint(step, t)
            files.set_status("running", checkpoint_step=step)
        progress(step, t)
        if interval_end:
            files.frame(step, t)
        if stop is not None and stop.requested:
            return step, t, True
    return step, t, False


def refuse_earlier(name: str, dirs, out_dir: str, restart, overwrite: bool, comm):
    """Without ``overwrite``, the files of an earlier run in ``dirs`` are an error."""
    rank = 0 if comm is None else comm.Get_rank()
    earlier = earlier_results(name, dirs, restart) if rank == 0 else None
    earlier = earlier if comm is None else comm.bcast(earlier)
    if earlier and not overwrite:
        ckpt = os.path.join(out_dir, f"{name}.checkpoint.h5")
        complete = earlier[0] == os.path.join(dirs[0], f"{name}.h5")
        go_on = f", or --restart {ckpt} to continue it" if ckpt in earlier and not complete else ""
        raise ParameterError(f"--out {out_dir}: {earlier[0]} holds an earlier run's result; allowed: --overwrite to "
                             f"replace it, another --out{go_on}")


def run_own_runner(scenario, params: dict, seeds, comm, *, out_dir, device, log) -> list:
    """A scenario that is not a particle flow (nonlocal diffusion) runs its own runner, on one rank."""
    if seeds is not None:
        raise ParameterError(f"--ensemble: scenario {scenario.name!r} is not a particle flow (it has its own runner); "
                             "ensembles are batches of particle flows: run its seeds one by one")
    if comm is not None and comm.Get_size() > 1:
        raise ParameterError(f"scenario {scenario.name!r} is not a particle flow (it has its own runner); "
                             "it runs on one rank only")
    t0 = wallclock.perf_counter()
    path, results = scenario.runner(params, out_dir=out_dir, device=device, log=log)
    return [RunResult(path, "", results, 0, wallclock.perf_counter() - t0, {}, checks_of(scenario, params, results))]


def restart_of(restart, params: dict, out_dir: str, name: str) -> tuple:
    """(checkpoint arrays, its step, the stopped run's file beside the checkpoint where ``out_dir``
    has none) of a ``restart`` (None: (None, 0, None)), whose parameters must be the run's."""
    if restart is None:
        return None, 0, None
    checkpoint, start_step, _, saved = read_checkpoint(restart)
    now = json.loads(json.dumps(params))
    if saved != now:
        changed = sorted(k for k in now if saved.get(k) != now[k])
        raise ParameterError(f"restart: parameters differ from the checkpoint's: {', '.join(changed)}")
    here, beside = (os.path.join(d, f"{name}.h5.part") for d in (out_dir, os.path.dirname(os.path.abspath(restart))))
    if os.path.exists(here):
        return checkpoint, start_step, None
    if not os.path.exists(beside):
        raise ParameterError(f"--restart {restart}: neither --out {out_dir} nor the checkpoint's folder holds "
                             f"the stopped run's {name}.h5.part, whose frames the run continues")
    return checkpoint, start_step, beside


def set_up(scenario, params: dict, overrides, seeds) -> tuple:
    """(set-up, parameters of each member): one run's, or a batched ensemble's of ``seeds``."""
    if seeds is None:
        setup = scenario.setup(params)
        check_initial_state(setup.particles)
        return setup, [params]
    member_params = [resolve(scenario.params, {**(overrides or {}), "seed": seed}) for seed in seeds]
    setups = [scenario.setup(p) for p in member_params]
    for s in setups:
        check_initial_state(s.particles)
    return (batch(setups, seeds) if len(seeds) > 1 else setups[0]), member_params


def run_meta(scenario, params: dict, setup, solver, comm) -> dict:
    """What the run's files record of it (H5MD attributes, the checkpoint's)."""
    model = setup.model
    meta = {"version": __version__, "device": solver.device, "device_name": wp.get_device(solver.device).name,
            "scenario": scenario.name, "kT": float(params.get("kT", 0.0)),
            "phase_solid": json.dumps(model.fluid.solid().tolist()), "terms": json.dumps([t.name for t in model.terms])}
    if setup.porosity:
        meta.update(porosity=setup.porosity[0], geometric_porosity=setup.porosity[1])
    if comm is not None:
        meta.update(ranks=comm.Get_size(), split_axis="xyz"[solver.decomposition.slabs.axis])
    return meta


def announcement(scenario, setup, solver, comm, plan, dt_max: float, limit: str, members: int) -> str:
    """The run's first line: particles, dt and its limit, steps, where, terms."""
    count, model = len(setup.particles["x"]), setup.model
    where = f"{comm.Get_size()} ranks (slabs along {'xyz'[solver.decomposition.slabs.axis]})" if comm is not None else "device"
    return (f"{scenario.name}: {count} particles" + (f" ({members} members of {count // members})" if members > 1 else "")
            + f", dt = {plan[0][1]:.4g} s (set by the {limit} limit {dt_max:.4g} s), "
            f"{sum(n for _, _, n in plan)} steps, {where} {solver.device}; terms: {', '.join(t.name for t in model.terms)}"
            + (f"; porosity {setup.porosity[0]:.5f} (particles), {setup.porosity[1]:.5f} (geometric)"
               if setup.porosity else ""))
