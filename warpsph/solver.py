"""Velocity Verlet (kick-drift-kick) time stepping of a model's kernels over a particle state.

One step (the model's plan, warpsph.plan, replayed by ``Solver.plan``): v += dt/2 a; x += dt v;
n, rho, P (density summation, or the terms' density stages); the terms' stages after the density
(the walls' pressure); a from the force pass; v += dt/2 a; the terms' stages at the end (C += dt
dC/dt). The per-particle updates before the first neighbour pass are one kernel, and those after
the force pass another (warpsph.engine); list builds and the calibration are plans too. Between
two steps of one ``advance`` with no list build between them, the second half of the one and the
first half of the next are one kernel: the same operations on each particle in the same order,
so the same numbers bit for bit, with one kernel's reads and writes fewer. The state is whole (both halves done) at every build and when ``advance`` returns.
The passes walk a Verlet list built from the sorted cells (or, list-free, the particles of the
cells around each particle), rebuilt when a particle has moved past a trigger (checked every few
steps, LAMMPS ``neigh_modify check yes``). The force pass uses the half-step velocity.
The acceleration is part of the state, so a restart continues bit for bit.

The same plan runs on one device (``WholeDomain``) and on one MPI rank's slab with its halo
(warpsph.parallel.halo.SlabHalo): there the halo exchanges between the passes refresh the halo
copies, and each stretch between two exchanges is one CUDA graph; on one device the exchanges are
nothing and a step is two graphs: the first half alone (or joined), then the rest; an ``advance``
ends with a third, its last step's second half. The drift in the first half
flags a particle past the list's trigger, so that the host reads the next step's check while the
rest of this step runs, not after the step with the device idle.
"""

from dataclasses import dataclass

import numpy as np
import warp as wp

from warpsph.diagnostics import Diagnostics, InstabilityError  # noqa: F401 (Solver.check raises it)
from warpsph.domain import Domain
from warpsph.engine import kernels_of
from warpsph.kernels.passes import SEARCHES, result_of
from warpsph.neighbours import CellList, NeighbourGrid, VerletList, make_box
from warpsph.parallel.whole import WholeDomain
from warpsph.params import ParameterError
from warpsph.plan import Launch
from warpsph.terms import At

SKIN = 0.1  # Verlet skin / support radius: the lists' radius is r_c (1 + SKIN)


@dataclass(frozen=True)
class Exchange:
    """A refresh of the halo copies' ``names`` in the step plan."""

    names: tuple


class Solver(Diagnostics):
    """Kick-drift-kick integrator (keyword arguments only).

    ``model``: warpsph.model.Model; ``state``: its warpsph.state.State; ``domain``: the box;
    ``device``; ``reorder``: sort the particles into cell order at every list build; ``graph``:
    replay each step as captured CUDA graphs (CUDA devices only); ``skin``: Verlet skin / support
    radius; ``cluster``: particles sharing one Verlet list (> 1 needs ``reorder``); ``search``:
    the passes walk Verlet lists ("lists"), or the particles of the cells around each particle
    ("cells": no lists in memory, the memory path; needs ``reorder``, one device);
    ``decomposition``: which particles this solver owns and how halos are kept (WholeDomain, or
    parallel.halo.SlabHalo on MPI ranks). A batched model (``Model.batched``: the members of an
    ensemble in one state, each in its own range of particles) runs on one device, without
    clusters; each member keeps the list builds of its run alone.

    The lists have radius r_c (1 + skin). At check points, every ``list_schedule(dt)[0]`` steps,
    they are rebuilt if a particle has moved more than the trigger since the last build; the
    decision reads only x, x_built, dt and the step index, so a restart makes the same ones. The
    check at the start of step k + 1 is the flags of step k's drift, read during step k; at a
    solver's first step, and after a build from outside ``advance``, it is ``moved_beyond``'s. The
    time step and the step counter live in device arrays (``control``), so a captured graph stays
    valid while they change.
    """

    def __init__(self, *, model, state, domain: Domain, device, reorder: bool = True, graph: bool = True,
                 skin: float = SKIN, cluster: int = 1, search: str = "lists", decomposition=None):
        if search not in SEARCHES:
            raise ParameterError(f"parameter 'search' = {search!r} is not allowed: must be one of {', '.join(SEARCHES)}")
        if search == "cells" and not (reorder and cluster == 1 and decomposition is None):
            raise ParameterError("search = 'cells' visits the particles sorted into cells, on one device: it needs "
                                 f"reorder = True, cluster = 1 and no MPI slabs (got reorder = {reorder!r}, cluster = "
                                 f"{cluster!r}{', MPI slabs' if decomposition is not None else ''})")
        if not (cluster == 1 or (reorder and 1 < cluster <= 64)):
            raise ParameterError(f"parameter 'cluster' = {cluster!r} is not allowed: must be 1, or 2 ... 64 "
                                 f"with particles sorted into cells (reorder)")
        if model.batched and (cluster != 1 or decomposition is not None):
            raise ParameterError(f"a batched ensemble ({model.members} members) runs on one device with cluster = 1; "
                                 f"got cluster = {cluster!r}" + (" over MPI ranks" if decomposition is not None else ""))
        self.model, self.domain, self.device = model, domain, str(device)
        self.decomposition = decomposition or WholeDomain()
        self.reorder = reorder and not self.decomposition.sorts
        self.graph = graph and wp.get_device(self.device).is_cuda
        self.skin, self.cluster, self.search = skin, cluster, search
        self.kernels = kernels_of(model, search)
        self.types = self.kernels.types
        self.local = self.decomposition.local_domain(domain)  # this solver's box (a rank's: its slab and halo)
        self.box = make_box(self.local.lo, self.local.hi, self.local.periodic)
        self.constants = model.constants(self.types, box=self.box, half_skin=0.5 * skin * model.fluid.support,
                                         device=self.device)
        self.control = self.types.Control()
        self.control.dt = wp.zeros(1, dtype=float, device=self.device)  # dt of the step [s]
        self.control.step = wp.zeros(1, dtype=wp.int32, device=self.device)  # index of the step
        self.control.fault = wp.zeros(5, dtype=wp.int32, device=self.device)
        self.control.trigger = wp.zeros(1, dtype=float, device=self.device)  # the list's trigger [m] at this dt
        self._clock = (None, None)  # host copy of (dt, step)
        self._no_out = result_of(wp.empty(0, dtype=float, device=self.device))
        self.builds = 0  # list builds so far
        self.set_state(state)

    def set_state(self, state):
        """Run on ``state`` (a new particle count: new grid and list)."""
        self.state = state
        self.particles = state.struct(self.types)
        self.grid = NeighbourGrid(lo=self.local.lo, hi=self.local.hi, periodic=self.local.periodic,
                                  radius=self.model.fluid.support * (1 + self.skin), count=state.count,
                                  dim=self.model.fluid.dim, device=self.device)
        if self.search == "cells":
            self.neighbours = CellList(self.grid, self.box, state.count, members=self.model.members)
        else:
            self.neighbours = VerletList(self.grid, self.box, state.count, cluster=self.cluster,
                                         members=self.model.members)
        self.member = state.member if self.model.batched else None
        self.control.moved = self.neighbours.flags
        self._segments = None  # the recorded step, made at the first step (after calibration)
        self._ahead = None  # ((dt, step), flags): the list check of the step's start, read during the step before

    # --- launches -----------------------------------------------------------------------------

    def _launch(self, kernel, *, neighbours: bool, dim=None, out=None, record: bool = False):
        inputs = [self.particles, self.constants, self.control]
        if neighbours:
            inputs = [self.neighbours.struct(), *inputs, self._no_out if out is None else result_of(out)]
        return wp.launch(kernel, dim=self.decomposition.owned(self) if dim is None else dim, inputs=inputs, device=self.device,
                         record_cmd=record)

    def _run(self, launch, record: bool = False, out=None):
        """Launch (or record) one kernel of the plan (warpsph.plan.Launch)."""
        return self._launch(self.kernels.named(launch.kernel), neighbours=launch.neighbours, out=out, record=record,
                            dim=self.model.members if launch.per_member else None)

    def replay(self, launches, members=None) -> dict:
        """Run a plan's ``launches`` in order (a list build, the calibration: warpsph.plan), each
        followed by the refresh of its halo fields; the solver's own steps (``Launch.host``) are its
        methods of that name. ``members``: of a batched ensemble, those whose list is rebuilt.
        Returns the result arrays (host, owned particles) of the stages that fill one, by TermStage."""
        results = {}
        for launch in launches:
            if launch.host:
                getattr(self, launch.kernel)(members)
                continue
            out = None
            if launch.stage is not None and launch.stage.stage.at is At.CALIBRATE:
                out = wp.zeros(self.state.count, dtype=launch.stage.stage.out_dtype, device=self.device)
            self._run(launch, out=out)
            self.decomposition.exchange(self, launch.halo)
            if out is not None:
                results[launch.stage] = out.numpy()[:self.decomposition.owned(self)]
        return results

    def migrate(self, members=None):
        """Particles to the rank that owns them (several ranks; on one device nothing)."""
        if self.decomposition.redistribute(self):
            self._segments = None

    def neighbour_list(self, members=None):
        """Sorted into cell order (``reorder``) and the Verlet list rebuilt at the current positions;
        in a batched ensemble, of ``members`` only (default: all), whose BUILD stages then run."""
        self.build_neighbours(sort=self.reorder, members=members)
        if self.member is not None:
            wp.copy(self.constants.member_built, self.neighbours.rebuild)

    def plan(self, joined: bool = False) -> list:
        """The launches of one step (the model's plan, warpsph.plan.StepPlan.step), recorded
        (arguments packed once; on the CPU packing costs more than a small system's kernels), each
        followed by the halo exchange of its fields: the first half (with ``joined``, the second
        half of the step before and then the first half, in one kernel), the passes, the clock. The
        step's second half is ``closing``, or the next step's first kernel."""
        plan = []
        for launch in self.model.plan.step(joined):
            plan += [self._run(launch, record=True), Exchange(launch.halo)]
        return plan

    def closing(self) -> list:
        """The launch of a step's second half alone (v += dt/2 a, the end's stages), recorded."""
        return [self._run(self.model.plan.closing(), record=True)]

    def _record(self):
        """The step as segments between halo exchanges, its first half alone in two forms (on its
        own, and joined to the step before: its drift flags the list check), and the closing
        second half; on CUDA each segment captured as a graph."""
        plan = self.plan()
        segments, current = [], []
        for item in plan[1:]:
            if isinstance(item, Exchange):
                if item.names and self.decomposition.exchanges:
                    segments += [current, item]
                    current = []
            else:
                current.append(item)
        segments.append(current)
        self._segments = {"first": self._captured(plan[:1]), "joined": self._captured(self.plan(joined=True)[:1]),
                          "rest": [self._captured(seg) for seg in filter(None, segments)],
                          "close": self._captured(self.closing())}

    def _captured(self, seg):
        """A segment of launches as a CUDA graph (``graph``), or as it is (an exchange, the CPU)."""
        if isinstance(seg, Exchange) or not self.graph:
            return seg
        with wp.ScopedCapture(device=self.device) as capture:
            for cmd in seg:
                cmd.launch()
        return capture.graph

    def _run_step(self, read_flags: bool = False, joined: bool = False):
        """One step's segments, its first half alone or ``joined`` to the second half of the step
        before; ``read_flags``: the drift's list flags copied to the host after the first half
        (``BuildTrigger.start_read``), before the rest runs."""
        for index, seg in enumerate([self._segments["joined" if joined else "first"], *self._segments["rest"]]):
            if index == 1 and read_flags:
                self.neighbours.start_read()
            if isinstance(seg, Exchange):
                self.decomposition.exchange(self, seg.names)
            else:
                self._launch_segment(seg)

    def _close(self):
        """The second half of the step before (v += dt/2 a, the end's stages): the state whole."""
        self._launch_segment(self._segments["close"])

    @staticmethod
    def _launch_segment(seg):
        if isinstance(seg, list):
            for cmd in seg:
                cmd.launch()
        else:
            wp.capture_launch(seg)

    @property
    def launches_per_step(self) -> int:
        """Kernel launches of one step of many (its first half joined to the second half of the step
        before; a captured CUDA graph counts one)."""
        if self._segments is None:
            self._record()
        return sum(1 if not isinstance(seg, (list, Exchange)) else len(seg) if isinstance(seg, list) else 0
                   for seg in [self._segments["joined"], *self._segments["rest"]])

    # --- passes ---------------------------------------------------------------------------------

    def number_density(self):
        """n, rho and P of the fluid particles at the current positions and Verlet list, copied to halos."""
        self._launch(self.kernels.density, neighbours=True)
        self.decomposition.exchange(self, tuple(f.name for f in self.model.fields if f.halo == "density"))

    def after_density(self):
        """The terms' stages after the density (the walls' pressure)."""
        self.replay(map(Launch.of_stage, self.model.plan.after_density))

    def derive_state(self):
        """rho and P (and, by summation, n) from the current state: on a restart, n comes from the
        checkpoint when a density stage (the continuity equation) carries it."""
        if not self.model.plan.summation:
            self._launch(self.kernels.state_from_n, neighbours=False)
            self.decomposition.exchange(self, ("n", "rho", "p"))
        else:
            self.number_density()
        self.after_density()

    def acceleration(self):
        """a (and the terms' rates, dC/dt) of the fluid particles from the current state, with the
        noise of the clock's step scaled for its dt."""
        self._launch(self.kernels.force, neighbours=True)

    # --- neighbour lists --------------------------------------------------------------------------

    def build_neighbours(self, *, sort: bool, from_built: bool = False, members=None):
        """Sort into cell order (``sort``) and rebuild the Verlet list (or the cells' starts) at the
        current positions, or at the positions of the last build (``from_built``: a restart
        rebuilds the order and the list of the run). ``members``: of a batched ensemble, 1 for
        each member to rebuild (default: all)."""
        s = self.state
        if self.member is not None:
            self.neighbours.rebuild.assign(np.ones(self.model.members, np.int32) if members is None
                                           else np.asarray(members, dtype=np.int32))
        if sort:  # every field, the views into the records among them (no 32-B scratch for the records)
            self.grid.sort_by_cell(list(s.arrays.values()), s.x_built if from_built else s.x, s.pid, self.member,
                                   self.neighbours.rebuild)
        if self.neighbours.build(s.x_built if from_built else s.x, s.x_built, self.member, in_order=sort):
            self._segments = None
        self.builds += 1

    def rebuild(self, members=None):
        """The list build of a step (the plan's ``list_build``); ``members``: those of a batched
        ensemble to rebuild (build_neighbours)."""
        self._ahead = None
        self.replay(self.model.plan.list_build(), members)
        if self.member is not None:
            self.constants.member_built.fill_(1)

    # --- calibration and start ------------------------------------------------------------------

    def fluid_mask(self) -> np.ndarray:
        """True for each owned fluid particle (of member 0 in a batched ensemble, whose members
        share its calibration: they start from one lattice)."""
        owned = self.decomposition.owned(self)
        mask = self.model.fluid.solid()[self.state.phase.numpy()[:owned]] == 0
        return mask & (self.member.numpy() == 0) if self.member is not None else mask

    def lattice_calibration(self) -> dict:
        """Measured on the current (initial) lattice by the plan's ``calibration``: n0 [1/m^d], the
        median fluid number density, and each term's own values from its CALIBRATE stages' results
        (the viscosity's second moment)."""
        results = self.replay(self.model.plan.calibration())
        fluid = self.fluid_mask()
        values = {"n0": float(np.median(self.state.n.numpy()[:self.decomposition.owned(self)][fluid]))}
        for t in self.model.terms:
            values.update(t.measure({ts.stage.name: a for ts, a in results.items() if ts.term == t.name}, fluid))
        return values

    def calibrate(self, values: dict, density=None):
        """What a calibration changes: the masses, m_i = rho0_k / n0 (phase k of i), so that the
        lattice of number density n0 is at rest at the reference densities whatever the kernel's
        lattice-sum error (or m_i = density_i / n0: ``density``, by particle id, the set-up's
        initial density, e.g. hydrostatic); and each term's device constants by its
        ``Term.calibrate`` (the viscosity: mu = rho0 nu / moment, so that the viscous Laplacian is
        exact on that lattice)."""
        if density is None:
            rho = self.model.fluid.densities()[self.state.phase.numpy()]
        else:
            rho = np.asarray(density, dtype=np.float64)[self.state.pid.numpy()]
        self.state.mass.assign((rho / values["n0"]).astype(np.float32))
        for t in self.model.terms:
            if t.Constants is not None:
                k = getattr(self.constants, t.name)
                t.calibrate(k, self.model, values)
                setattr(self.constants, t.name, k)
        self._segments = None  # the constants are packed into the recorded launches

    def set_clock(self, dt: float, step: int):
        """dt [s] and index of the next step, in the device clock (with the list's trigger at dt)."""
        if self._clock != (dt, step):
            if self._clock[0] != dt:
                self.control.trigger.fill_(self.list_schedule(dt)[1])
            self.control.dt.fill_(dt)
            self.control.step.fill_(step)
            self._clock = (dt, step)

    def initialise(self, dt: float):
        """Forces at t = 0 for a first step of dt [s] (once on a fresh state; a restart loads ``a``).
        Their noise is that of step -1 (counter 2^32 - 1)."""
        self.set_clock(dt, -1)
        self.number_density()
        self.after_density()
        self.acceleration()

    # --- stepping ---------------------------------------------------------------------------------

    def list_schedule(self, dt: float) -> tuple:
        """(steps between checks of the list, trigger displacement [m]): Model.list_schedule."""
        return self.model.list_schedule(dt, self.skin)

    def advance(self, dt: float, first_step: int, count: int, time: float | None = None):
        """Take ``count`` steps of dt [s], numbered from ``first_step``; ``time`` [s] is the time at
        its start, which a model with bodies moving in time needs (their velocities are set before
        each step)."""
        every, trigger = self.list_schedule(dt)
        boundary = self.model.boundary
        moving = boundary is not None and boundary.moves_in_time()
        if moving and time is None:
            raise ValueError("Solver.advance: bodies move in time, so the time of the first step is needed")
        self.set_clock(dt, first_step)
        joined = False  # the step before left its second half to this step's first kernel
        for k, step in enumerate(range(first_step, first_step + count)):
            if step % every == 0:
                ahead, self._ahead = self._ahead, None
                if ahead is not None and ahead[0] == (dt, step):
                    moved = ahead[1]  # read while the step before ran
                else:
                    s = self.state
                    moved = self.neighbours.moved(s.x, s.x_built, trigger, self.decomposition.owned(self), self.member)
                if self.decomposition.any(bool(moved.any())):
                    if joined:
                        self._close()
                        joined = False
                    self.check()  # a broken step must not migrate
                    self.rebuild(moved if self.member is not None else None)
            if self._segments is None:
                self._record()
            if moving:
                boundary.control(getattr(self.constants, boundary.name), time + k * dt, dt)
            look = (step + 1) % every == 0  # the next step checks the list: read the drift's flags of this one
            self._run_step(read_flags=look, joined=joined)
            joined = True
            if look:
                self._ahead = ((dt, step + 1), self.neighbours.finish_read())
        if joined:
            self._close()
        self._clock = (dt, first_step + count)
