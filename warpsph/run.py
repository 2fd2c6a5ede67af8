"""Running a scenario: time-step schedule, output frames, checkpoints, restart, progress; on one
device, over the MPI ranks of a communicator (one slab each), or as the members of a batched
ensemble on one device (``run_batch``), with the same loop."""

from dataclasses import dataclass
import glob
import inspect
import json
import math
import os
import shutil
import signal
import sys
import threading
import time as wallclock

import numpy as np
import warp as wp

from warpsph import __version__, memory
from warpsph.io import H5MDWriter, atomic_path, read_checkpoint, write_checkpoint
from warpsph.kernels.smoothing import get_kernel
from warpsph.members import batch, split_members
from warpsph.model import CORE_FIELDS
from warpsph.params import ParameterError, resolve, to_toml
from warpsph.provenance import commit
from warpsph.solver import SKIN, InstabilityError, Solver
from warpsph.state import State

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


class Progress:
    """Step, simulated time, time elapsed and left, particle-steps per second: one line on a
    terminal. The rate is measured from the first call (the end of the first chunk of steps), so
    that compilation and graph capture before it do not enter the estimate. ``clock`` [s] is the
    wall clock (a test passes its own)."""

    def __init__(self, total_steps: int, count: int, quiet: bool, clock=wallclock.perf_counter):
        self.total, self.count, self.quiet, self.clock = total_steps, count, quiet, clock
        self.tty = sys.stderr.isatty()
        self.t0 = clock()
        self.reference = None  # (time, step) of the first call
        self.last = 0.0

    def __call__(self, step: int, t: float, force=False):
        now = self.clock()
        if self.reference is None:
            self.reference = (now, step)
            self.last = now
            return
        if self.quiet or (not force and now - self.last < (0.5 if self.tty else 10.0)):
            return
        self.last = now
        t_ref, step_ref = self.reference
        rate = max(step - step_ref, 1) / max(now - t_ref, 1e-9)
        left = (self.total - step) / rate
        line = (f"step {step}/{self.total}  t = {t:.5g} s  {rate * self.count:.3g} particle-steps/s  "
                f"{now - self.t0:.0f} s elapsed, {left:.0f} s left")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n", file=sys.stderr, flush=True)

    def done(self):
        if self.tty and not self.quiet and self.reference is not None:
            print(file=sys.stderr)


@dataclass
class RunResult:
    path: str  # the H5MD file
    checkpoint: str
    results: dict  # the scenario's results (rank 0)
    steps: int
    wall_time: float  # [s]
    final: dict  # primary fields at the end, id order (rank 0)
    checks: list = ()  # the scenario's Checks of its results (rank 0, a complete run)

    @property
    def passed(self) -> bool:
        """Whether every check of the run passed (True where the scenario has none)."""
        return all(c.passed for c in self.checks)


def checks_of(scenario, params: dict, results: dict) -> list:
    """The scenario's Checks of ``results`` (none where it has no check)."""
    return list(scenario.check(params, results)) if scenario.check is not None else []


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


def write_setup(path: str, name: str, params: dict, header: dict):
    """The run's full set-up as TOML at ``path`` (``warpsph run PATH`` runs it again)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(atomic_path(path), "w") as f:
        f.write(to_toml(name, params, header))
    os.replace(atomic_path(path), path)


def defined_in(scenario) -> dict:
    """{"defined_in": the source file of a scenario of one's own}; {} for one of warpsph's."""
    from warpsph.scenarios import SCENARIOS

    if SCENARIOS.get(scenario.name) is scenario:
        return {}
    function = scenario.setup or scenario.runner
    return {"defined_in": os.path.abspath(inspect.getsourcefile(function) or function.__module__)}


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


def start(setup, device, *, comm=None, split_axis=None, checkpoint=None, search: str = "lists") -> Solver:
    """A solver on the set-up's particles, calibrated on the initial lattice, with the Verlet list
    built: on one device, or on this rank's slab of ``comm`` (rank 0 calibrates on the global
    lattice and broadcasts: the same values as one rank, bit for bit). ``checkpoint``: arrays of a
    restart, which replace the initial state; ``search``: the neighbour search (Solver)."""
    model = setup.model
    if comm is None:
        device = str(wp.get_device(device))
        solver = Solver(model=model, state=State.from_numpy(model.fields, setup.particles, device),
                        domain=setup.domain, device=device, search=search)
        solver.calibrate(solver.lattice_calibration(), setup.density)
        if checkpoint is not None:
            for name in solver.state.primary():
                getattr(solver.state, name).assign(checkpoint[name])
            solver.build_neighbours(sort=solver.reorder, from_built=True)  # the order and list the run had
        return solver
    from warpsph.parallel.decomposition import plan_slabs
    from warpsph.parallel.halo import SlabHalo
    from warpsph.parallel.launch import rank_device

    slabs = plan_slabs(setup.domain, model.fluid.dim, model.fluid.support, comm.Get_size(), split_axis)
    device = rank_device(comm, device)
    part = SlabHalo(comm, slabs, model.fields, setup.domain, device)
    values = None
    if part.rank == 0:
        values = Solver(model=model, state=State.from_numpy(model.fields, setup.particles, device), domain=setup.domain,
                        device=device, graph=False).lattice_calibration()
    values = part.broadcast(values)
    initial = State.from_numpy(model.fields, setup.particles, "cpu")
    host = checkpoint if checkpoint is not None else initial.to_numpy(initial.primary())
    solver = Solver(model=model, state=part.distribute(host, "x" if checkpoint is None else "x_built"),
                    domain=setup.domain, device=device, decomposition=part, search=search)
    solver.calibrate(values, setup.density)
    solver.build_neighbours(sort=False, from_built=checkpoint is not None)
    return solver


class Interrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (SIGINT) at the end of a chunk of steps, its checkpoint written and
    its file closed as a stopped run's: ``results``, the RunResults of the stopped run(s)."""

    def __init__(self, results: list):
        super().__init__(f"stopped by Ctrl-C at step {results[0].steps}")
        self.results = results


class StopRequest:
    """Notes Ctrl-C (SIGINT) while a run goes, so that it stops at the end of its chunk of steps
    (``requested``); a second Ctrl-C stops it at once (KeyboardInterrupt). Python's handler is
    back after ``restore``. Only the main thread receives signals: elsewhere it notes nothing."""

    def __init__(self):
        self.requested = False
        main = threading.current_thread() is threading.main_thread()
        self.previous = signal.signal(signal.SIGINT, self._note) if main else None

    def _note(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def restore(self):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
            self.previous = None


class CompileNotice:
    """Says once, through ``log``, that Warp is compiling kernels (the first run of a model, tens
    of seconds on a CPU), as soon as a build folder of this process appears in Warp's kernel cache;
    ``stop`` ends the watch."""

    def __init__(self, log, device):
        wp.init()  # the kernel cache's folder is known from here on
        self.log, self.device, self.done = log, device, threading.Event()
        self.pattern = os.path.join(wp.config.kernel_cache_dir, f"*_p{os.getpid()}_t*")
        threading.Thread(target=self._watch, daemon=True).start()

    def _watch(self):
        while not self.done.wait(0.25):
            if glob.glob(self.pattern):
                self.log(f"compiling Warp kernels for this model on {self.device} (once: later runs load them "
                         f"from {wp.config.kernel_cache_dir})")
                return

    def stop(self):
        self.done.set()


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
    of ``seeds``, one device): one loop for both."""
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
    earlier = earlier_results(scenario.name, dirs, restart) if rank == 0 else None
    earlier = earlier if comm is None else comm.bcast(earlier)
    if earlier and not overwrite:
        ckpt = os.path.join(out_dir, f"{scenario.name}.checkpoint.h5")
        complete = earlier[0] == os.path.join(dirs[0], f"{scenario.name}.h5")
        go_on = f", or --restart {ckpt} to continue it" if ckpt in earlier and not complete else ""
        raise ParameterError(f"--out {out_dir}: {earlier[0]} holds an earlier run's result; allowed: --overwrite to "
                             f"replace it, another --out{go_on}")
    if seeds is not None and scenario.runner is not None:
        raise ParameterError(f"--ensemble: scenario {scenario.name!r} is not a particle flow (it has its own runner); "
                             "ensembles are batches of particle flows: run its seeds one by one")
    if scenario.runner is not None:
        if comm is not None and comm.Get_size() > 1:
            raise ParameterError(f"scenario {scenario.name!r} is not a particle flow (it has its own runner); "
                                 "it runs on one rank only")
        t0 = wallclock.perf_counter()
        path, results = scenario.runner(params, out_dir=out_dir, device=device, log=log)
        return [RunResult(path, "", results, 0, wallclock.perf_counter() - t0, {}, checks_of(scenario, params, results))]
    checkpoint = None
    stopped_elsewhere = None  # the stopped run's file beside the checkpoint, where out_dir has none
    if restart is not None:
        checkpoint, start_step, _, saved = read_checkpoint(restart)
        now = json.loads(json.dumps(params))
        if saved != now:
            changed = sorted(k for k in now if saved.get(k) != now[k])
            raise ParameterError(f"restart: parameters differ from the checkpoint's: {', '.join(changed)}")
        here, beside = (os.path.join(d, f"{scenario.name}.h5.part")
                        for d in (out_dir, os.path.dirname(os.path.abspath(restart))))
        if not os.path.exists(here):
            if not os.path.exists(beside):
                raise ParameterError(f"--restart {restart}: neither --out {out_dir} nor the checkpoint's folder holds "
                                     f"the stopped run's {scenario.name}.h5.part, whose frames the run continues")
            stopped_elsewhere = beside
    what = scenario.name + (" with " + ", ".join(f"{k} = {v}" for k, v in overrides.items()) if overrides else "")
    members = 1 if seeds is None else len(seeds)
    if comm is None and scenario.count is not None:  # before the set-up's arrays are made
        memory.check(lower_estimate(scenario, params, members, search), device, what)
    if seeds is None:
        member_params = [params]
        setup = scenario.setup(params)
        check_initial_state(setup.particles)
    else:
        member_params = [resolve(scenario.params, {**(overrides or {}), "seed": seed}) for seed in seeds]
        setups = [scenario.setup(p) for p in member_params]
        for s in setups:
            check_initial_state(s.particles)
        setup = batch(setups, seeds) if len(seeds) > 1 else setups[0]
    if comm is None:
        memory.check(memory_estimate(setup, search), device, what)
    dt_max, limit = choose_dt(setup)
    plan = schedule(setup.t_out, dt_max)
    total = sum(n for _, _, n in plan)
    model, dim = setup.model, setup.model.fluid.dim
    primary = [f.name for f in model.fields if f.primary]
    if checkpoint is not None and sorted(checkpoint) != sorted(primary):
        raise ParameterError(f"restart: the checkpoint holds the fields {sorted(checkpoint)}; this model's are "
                             f"{sorted(primary)}")
    outputs = stored_fields(model, setup.frame_fields)
    notice = CompileNotice(log, device or str(wp.get_device()))
    solver = start(setup, device, comm=comm, split_axis=split_axis, checkpoint=checkpoint, search=search)
    part, count = solver.part, len(setup.particles["x"])
    meta = {"version": __version__, "device": solver.device, "device_name": wp.get_device(solver.device).name,
            "scenario": scenario.name, "kT": float(params.get("kT", 0.0)),
            "phase_solid": json.dumps(model.fluid.solid().tolist()), "terms": json.dumps([t.name for t in model.terms])}
    if setup.porosity:
        meta.update(porosity=setup.porosity[0], geometric_porosity=setup.porosity[1])
    if comm is not None:
        meta.update(ranks=comm.Get_size(), split_axis="xyz"[part.slabs.axis])
    metas = [{**meta, "seed": int(p.get("seed", 0))} for p in member_params]
    where = f"{comm.Get_size()} ranks (slabs along {'xyz'[part.slabs.axis]})" if comm is not None else "device"
    log(f"{scenario.name}: {count} particles" + (f" ({members} members of {count // members})" if members > 1 else "")
        + f", dt = {plan[0][1]:.4g} s (set by the {limit} limit {dt_max:.4g} s), "
        f"{total} steps, {where} {solver.device}; terms: {', '.join(t.name for t in model.terms)}"
        + (f"; porosity {setup.porosity[0]:.5f} (particles), {setup.porosity[1]:.5f} (geometric)" if setup.porosity else ""))
    paths = [os.path.join(d, f"{scenario.name}.h5") for d in dirs]
    ckpts = [os.path.join(d, f"{scenario.name}.checkpoint.h5") for d in dirs]
    if rank == 0:
        for old in [p for path in paths for p in (path, path[:-3] + ".xdmf")] if overwrite else ():
            if os.path.exists(old):  # the folder never holds the results of two runs
                os.remove(old)
        for d, p in zip(dirs, member_params):
            write_setup(os.path.join(d, f"{scenario.name}.toml"), scenario.name, p,
                        {"version": __version__, "commit": commit(), "device": meta["device_name"],
                         **defined_in(scenario)})
        if stopped_elsewhere is not None:
            shutil.copyfile(stopped_elsewhere, atomic_path(paths[0]))
            os.replace(atomic_path(paths[0]), paths[0] + ".part")
    with_member = ["member"] if model.batched else []

    def gather(names, wrap=False):  # in id order: the ids travel whether or not a frame stores them
        ids = [] if "pid" in names else ["pid"]
        host = part.gather(solver, names + ids + with_member, wrap=wrap)
        return None if host is None else split_members(host, members)

    def save_checkpoint(step, t):
        hosts = gather(primary)
        if rank == 0:
            for ckpt, host, p, m in zip(ckpts, hosts, member_params, metas):
                write_checkpoint(ckpt, host, step=step, time=t, parameters=p, meta=m)
        return hosts

    boundary = model.boundary  # the term of the solid bodies (warpsph.terms.Boundary), or None

    def frame(step, t):
        hosts = gather([f.name for f in outputs], wrap=True)
        bodies = solver.body_forces() if boundary is not None and boundary.bodies else None
        if rank == 0:
            for k, writer in enumerate(writers):
                writer.write_frame(step, t, hosts[k])
                if bodies is not None:
                    writer.write_bodies(step, t, [b.name for b in boundary.bodies], bodies[k])

    def set_status(status, **values):
        for writer, ckpt in zip(writers, ckpts):
            writer.set_status(status, **{**values, **({"checkpoint": os.path.abspath(ckpt)} if "checkpoint_step" in values
                                                      else {})})

    def results_of(hosts, complete):
        if rank != 0:
            return [RunResult(path, ckpt, {}, step, wall, {}) for path, ckpt in zip(paths, ckpts)]
        return [RunResult(path if complete else path + ".part", ckpt, res, step, wall, host, checks)
                for path, ckpt, res, host, checks in zip(paths, ckpts, results, hosts, verdicts)]

    writers = []
    if restart is None:
        solver.initialise(plan[0][1])
        start_step = 0
    else:
        solver.derive_state()
    masses = gather(["mass", "pid"])
    if rank == 0:
        writers = [H5MDWriter(path, parameters=p, meta=m, domain=setup.domain, dim=dim, mass=host["mass"],
                              fields=outputs, resume=restart is not None)
                   for path, p, m, host in zip(paths, member_params, metas, masses)]
    if restart is None:
        frame(0, 0.0)
        save_checkpoint(0, 0.0)
    elif rank == 0:
        writers[0].truncate_after(start_step)

    notice.stop()
    progress = Progress(total, count, quiet or rank != 0)
    t0 = wallclock.perf_counter()
    step, t, results, verdicts = start_step, 0.0, [{} for _ in range(members)], [[] for _ in range(members)]
    stop = StopRequest() if comm is None else None  # Ctrl-C: over MPI ranks, mpirun's own handling
    try:
        stopped = False  # by stop_step or Ctrl-C, before the end of the schedule
        for chunk in step_chunks(plan, start_step, stop_step, checkpoint_every):
            if chunk is None:
                stopped = True
                break
            dt, first, n, t, interval_end = chunk
            solver.advance(dt, first, n, time=t - n * dt)
            step = first + n
            solver.check()  # before any output, so that no file holds a broken state
            if step % checkpoint_every == 0:
                save_checkpoint(step, t)
                if rank == 0:
                    set_status("running", checkpoint_step=step)
            progress(step, t)
            if interval_end:
                frame(step, t)
            if stop is not None and stop.requested:
                stopped = True
                break
        if stopped:
            solver.check()
            final = save_checkpoint(step, t)
            wall = wallclock.perf_counter() - t0
            if rank == 0:
                set_status("stopped", checkpoint_step=step)
                for writer in writers:
                    writer.close(complete=False)
            if stop is not None and stop.requested:
                raise Interrupted(results_of(final, complete=False))
            return results_of(final, complete=False)
    except InstabilityError as exc:
        if rank == 0:
            for writer in writers:
                writer.set_status("unstable", error=str(exc))
                writer.close(complete=False)
        last = ", ".join(c for c in ckpts if os.path.exists(c)) or "none"
        raise InstabilityError(f"{exc}; last good checkpoint: {last}") from None
    finally:
        if stop is not None:
            stop.restore()
    progress.done()
    wall = wallclock.perf_counter() - t0
    final = save_checkpoint(step, t)
    migrated = part.migrations()
    if rank == 0:
        set_status("running", checkpoint_step=step, wall_time=wall, timed_steps=step - start_step,
                   **({"migrated": migrated} if comm is not None else {}))
        for k, writer in enumerate(writers):
            if scenario.analyse is not None:
                writer.flush()
                results[k] = scenario.analyse(member_params[k], writer.f)
                verdicts[k] = checks_of(scenario, member_params[k], results[k])
                writer.write_results(results[k], verdicts[k])
            writer.close(complete=True)
    taken = step - start_step
    log(f"{scenario.name}: {taken} steps"
        + (f" (steps {start_step} to {step}, from the checkpoint)" if start_step else "") + f" in {wall:.2f} s ({taken * count / max(wall, 1e-9):.3g} particle-steps/s)"
        + (f", {migrated} particle migrations" if comm is not None else ""))
    return results_of(final, complete=True)
