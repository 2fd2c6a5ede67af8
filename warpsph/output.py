"""The files of a run, or of each member of a batched ensemble: the set-up (TOML), the H5MD
frames with the force and torque on each body, the checkpoints, the status, and at the end the
scenario's results and checks (warpsph.io writes them; this says when and what)."""

from dataclasses import dataclass
import inspect
import os
import shutil
import time as wallclock

from warpsph import __version__
from warpsph.io import H5MDWriter, atomic_path, write_checkpoint
from warpsph.members import split_members
from warpsph.params import to_toml
from warpsph.provenance import commit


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


def write_setup(path: str, name: str, params: dict, header: dict):
    """The run's full set-up as TOML at ``path`` (``warpsph run PATH`` runs it again)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(atomic_path(path), "w") as f:
        f.write(to_toml(name, params, header))
    os.replace(atomic_path(path), path)


def defined_in(scenario) -> dict:
    """{"defined_in": the source file of a scenario of one's own}; {} for one of warpsph's."""
    from warpsph.scenarios import get_scenario

    try:
        if get_scenario(scenario.name) is scenario:
            return {}
    except ValueError:  # a name of its own
        pass
    function = scenario.setup or scenario.runner
    return {"defined_in": os.path.abspath(inspect.getsourcefile(function) or function.__module__)}


class RunFiles:
    """The files of ``scenario``'s run in each of ``dirs`` (one per member), from ``solver``'s
    state: ``outputs``, the fields each frame stores; ``primary``, those a checkpoint holds. The
    gathers are collective over MPI ranks; rank 0 writes."""

    def __init__(self, scenario, setup, solver, dirs, member_params, meta: dict, *, rank: int, outputs, primary):
        self.scenario, self.setup, self.solver, self.rank = scenario, setup, solver, rank
        self.member_params, self.outputs, self.primary = member_params, outputs, primary
        self.metas = [{**meta, "seed": int(p.get("seed", 0))} for p in member_params]
        self.paths = [os.path.join(d, f"{scenario.name}.h5") for d in dirs]
        self.ckpts = [os.path.join(d, f"{scenario.name}.checkpoint.h5") for d in dirs]
        self.dirs, self.device_name = dirs, meta["device_name"]
        self.with_member = ["member"] if setup.model.batched else []
        self.writers = []

    def prepare(self, overwrite: bool, stopped_elsewhere):
        """Before the first step: the earlier run's files removed (``overwrite``), each member's
        set-up written, and the stopped run's file copied in from beside its checkpoint."""
        if self.rank != 0:
            return
        for old in [p for path in self.paths for p in (path, path[:-3] + ".xdmf")] if overwrite else ():
            if os.path.exists(old):  # the folder never holds the results of two runs
                os.remove(old)
        name = self.scenario.name
        for d, p in zip(self.dirs, self.member_params):
            write_setup(os.path.join(d, f"{name}.toml"), name, p, {"version": __version__, "commit": commit(),
                                                                   "device": self.device_name,
                                                                   **defined_in(self.scenario)})
        if stopped_elsewhere is not None:
            shutil.copyfile(stopped_elsewhere, atomic_path(self.paths[0]))
            os.replace(atomic_path(self.paths[0]), self.paths[0] + ".part")

    def open(self, *, resume: bool, start_step: int):
        """The H5MD files, with the first frame and checkpoint of a fresh run (the forces at t = 0
        initialised), or cut back to the checkpoint's step (``resume``)."""
        masses = self.gather(["mass", "pid"])
        if self.rank == 0:
            setup = self.setup
            self.writers = [H5MDWriter(path, parameters=p, meta=m, domain=setup.domain, dim=setup.model.fluid.dim,
                                       mass=host["mass"], fields=self.outputs, resume=resume)
                            for path, p, m, host in zip(self.paths, self.member_params, self.metas, masses)]
        if not resume:
            self.frame(0, 0.0)
            self.checkpoint(0, 0.0)
        elif self.rank == 0:
            self.writers[0].truncate_after(start_step)

    def gather(self, names, wrap=False):
        """Each member's host arrays of ``names`` in id order (rank 0; None elsewhere): the ids
        travel whether or not a frame stores them."""
        ids = [] if "pid" in names else ["pid"]
        host = self.solver.decomposition.gather(self.solver, names + ids + self.with_member, wrap=wrap)
        return None if host is None else split_members(host, len(self.paths))

    def checkpoint(self, step: int, t: float):
        """Each member's checkpoint at ``step`` (time ``t`` [s]); its host arrays."""
        hosts = self.gather(self.primary)
        if self.rank == 0:
            for ckpt, host, p, m in zip(self.ckpts, hosts, self.member_params, self.metas):
                write_checkpoint(ckpt, host, step=step, time=t, parameters=p, meta=m)
        return hosts

    def frame(self, step: int, t: float):
        """A frame of each member, with the force and torque on each body of the model's boundary."""
        hosts = self.gather([f.name for f in self.outputs], wrap=True)
        boundary = self.setup.model.boundary  # the term of the solid bodies (warpsph.terms.Boundary), or None
        bodies = self.solver.body_forces() if boundary is not None and boundary.bodies else None
        if self.rank == 0:
            for k, writer in enumerate(self.writers):
                writer.write_frame(step, t, hosts[k])
                if bodies is not None:
                    writer.write_bodies(step, t, [b.name for b in boundary.bodies], bodies[k])

    def set_status(self, status: str, **values):
        for writer, ckpt in zip(self.writers, self.ckpts):
            writer.set_status(status, **{**values, **({"checkpoint": os.path.abspath(ckpt)}
                                                      if "checkpoint_step" in values else {})})

    def stop(self, step: int, t: float, t0: float) -> list:
        """A run stopped before the end of its schedule: its checkpoint, its files left ``.part``."""
        final = self.checkpoint(step, t)
        wall = wallclock.perf_counter() - t0
        if self.rank == 0:
            self.set_status("stopped", checkpoint_step=step)
            for writer in self.writers:
                writer.close(complete=False)
        return self.results_of(final, step, wall, complete=False)

    def unstable(self, exc) -> str:
        """A run that broke a stability criterion: its files say so; the last good checkpoints."""
        if self.rank == 0:
            for writer in self.writers:
                writer.set_status("unstable", error=str(exc))
                writer.close(complete=False)
        return ", ".join(c for c in self.ckpts if os.path.exists(c)) or "none"

    def finish(self, step: int, t: float, wall: float, start_step: int, migrated=None) -> list:
        """The end of a complete run: its checkpoint, status, the scenario's results and checks."""
        final = self.checkpoint(step, t)
        results = [{} for _ in self.paths]
        verdicts = [[] for _ in self.paths]
        if self.rank == 0:
            self.set_status("running", checkpoint_step=step, wall_time=wall, timed_steps=step - start_step,
                            **({"migrated": migrated} if migrated is not None else {}))
            for k, writer in enumerate(self.writers):
                if self.scenario.analyse is not None:
                    writer.flush()
                    results[k] = self.scenario.analyse(self.member_params[k], writer.f)
                    verdicts[k] = checks_of(self.scenario, self.member_params[k], results[k])
                    writer.write_results(results[k], verdicts[k])
                writer.close(complete=True)
        return self.results_of(final, step, wall, complete=True, results=results, verdicts=verdicts)

    def results_of(self, hosts, step: int, wall: float, *, complete: bool, results=None, verdicts=None) -> list:
        if self.rank != 0:
            return [RunResult(path, ckpt, {}, step, wall, {}) for path, ckpt in zip(self.paths, self.ckpts)]
        results = results or [{} for _ in self.paths]
        verdicts = verdicts or [[] for _ in self.paths]
        return [RunResult(path if complete else path + ".part", ckpt, res, step, wall, host, checks)
                for path, ckpt, res, host, checks in zip(self.paths, self.ckpts, results, hosts, verdicts)]
