"""Several MPI ranks: slab domain decomposition of one run, and ensembles of independent runs.

Decomposition. The global box is cut along one axis (``Slabs.axis``) into equal slabs, one per
rank; each rank owns the particles whose position lies in its slab and keeps them, on its own
device (``cuda:<local rank>`` or the CPU), first in its arrays, followed by *halo copies* of
the neighbouring ranks' particles within the Verlet-list radius r_list = r_c (1 + skin) of its
slab edges. Across a periodic seam the copies carry positions shifted by the period, so the
rank's own box is non-periodic along the split axis (the other axes keep their periodicity).

Schedule (LAMMPS-like). At the check points of the one-rank run (``Solver.list_schedule``)
each rank looks for an owned particle moved more than the trigger since the last build; if
any rank has one, all rebuild the Verlet list: particles that left their slab *migrate* to
the neighbour (positions wrapped across the seam), the halo set is chosen and sent
with every primary field, and the list is built over owned + halo particles. At the other steps
the same halo set is refreshed by *forward communication*: x, v, C after the drift, and n, rho,
P after the density pass (the force pass reads n_j and P_j of halo particles). This second
exchange keeps the halo one list radius thick; computing n on a halo twice as thick instead
would double the halo's memory and density work (slabs in a scaling run are a few r_c wide) to
save one exchange of 3 floats per halo particle. A particle j within r_c of an owned particle i
at any step was within r_list of it at the build (neither moved more than skin/2: the drift
checks), so the halo set chosen at the build stays complete.

Random stresses are keyed by persistent ids (kernels.philox), so they are the same on any
number of ranks. Mass calibration and viscous renormalisation take medians over the global
initial lattice: rank 0 computes them once with the ordinary ``Solver`` and broadcasts them, so
they equal the one-rank values bit for bit. Sums run in a different order on different
decompositions, so states agree to float32 rounding, not bit for bit. Output: rank 0 gathers
the particles (id order) and writes the usual H5MD file and checkpoints (global arrays), so a
run continues on any number of ranks.

Ensembles: N realisations of a scenario, seeds seed, seed + 1, ..., shared round-robin over the
ranks; rank 0 writes each result per realisation, its mean and standard error.
"""

from dataclasses import dataclass
import json
import math
import os
import shutil
import subprocess
import sys
import time as wallclock

import h5py
import numpy as np
import warp as wp

from warpsph import __version__
from warpsph.io import H5MDWriter, atomic_path, read_checkpoint, write_checkpoint
from warpsph.kernels import fluid
from warpsph.neighbours import gather
from warpsph.params import ParameterError, resolve
from warpsph.run import (Progress, RunResult, check_initial_state, choose_dt, run, schedule, sorted_by_id,
                         step_chunks)
from warpsph.solver import Domain, InstabilityError, Solver
from warpsph.state import DERIVED, PRIMARY, ParticleState

FIELDS = {**PRIMARY, **DERIVED}
SKIN = 0.1  # Verlet skin / support radius (Solver's default)
HALO_MARGIN = 1e-6  # relative: the halo band is chosen in float64, the list is built in float32
MPI_ENV = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE")  # set by mpirun (OpenMPI, MPICH/Slurm, PMIx)


def launched_ranks() -> int:
    """Number of ranks of the mpirun that started this process (0 when not under mpirun)."""
    for name in MPI_ENV:
        if name in os.environ:
            return int(os.environ[name])
    return 0


def mpirun_command(ranks: int) -> list:
    """``mpirun -n ranks`` with what OpenMPI needs in a container: --oversubscribe (more ranks
    than cores), ranks that yield the core while they wait (other processes share it),
    --allow-run-as-root when root, and the shared-memory transport without cross-memory attach
    (often forbidden in containers)."""
    launcher = shutil.which("mpirun") or shutil.which("mpiexec")
    if launcher is None:
        raise ParameterError(f"--ranks {ranks}: no mpirun or mpiexec on PATH; install MPI "
                             "(Debian: apt-get install openmpi-bin libopenmpi-dev) and mpi4py")
    cmd = [launcher, "-n", str(ranks)]
    if "Open MPI" in subprocess.run([launcher, "--version"], capture_output=True, text=True).stdout:
        cmd += ["--oversubscribe", "--mca", "mpi_yield_when_idle", "1", "--mca", "btl_vader_single_copy_mechanism", "none"]
        if os.geteuid() == 0:
            cmd.append("--allow-run-as-root")
    return cmd


def world():
    """MPI.COMM_WORLD (mpi4py imported here, so that one-rank runs do not need it)."""
    try:
        from mpi4py import MPI
    except ImportError:
        raise ParameterError("several ranks need mpi4py: pip install mpi4py (and an MPI library, e.g. "
                             "Debian's openmpi-bin libopenmpi-dev)") from None
    return MPI.COMM_WORLD


def rank_device(comm, requested):
    """The device of this rank: ``cuda:<local rank>`` when CUDA is present (or ``requested`` is
    'cuda'), else the CPU; an explicit ``cpu`` or ``cuda:N`` is used as given."""
    from mpi4py import MPI

    if requested not in (None, "cuda"):
        return str(wp.get_device(requested))
    gpus = wp.get_cuda_device_count()
    if gpus == 0:
        if requested == "cuda":
            raise ParameterError("--device cuda: no CUDA device on this node")
        return "cpu"
    local = comm.Split_type(MPI.COMM_TYPE_SHARED).Get_rank()
    return f"cuda:{local % gpus}"


# --- decomposition -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Slabs:
    """Equal slabs of [lo, lo + length) [m] along ``axis``, one per rank, and the halo width [m]."""

    axis: int
    ranks: int
    lo: float
    length: float
    periodic: bool
    halo: float  # Verlet-list radius r_c (1 + skin) [m]

    @property
    def width(self) -> float:
        return self.length / self.ranks

    def bounds(self, rank: int) -> tuple:
        """[lo, hi) of the slab of ``rank`` [m]."""
        return self.lo + rank * self.width, self.lo + (rank + 1) * self.width

    def owner(self, xa: np.ndarray) -> np.ndarray:
        """Rank whose slab holds each coordinate xa [m] along the axis."""
        k = np.floor((xa.astype(np.float64) - self.lo) / self.width)
        return np.clip(k, 0, self.ranks - 1).astype(np.int64)

    def neighbours(self, rank: int) -> tuple:
        """(left, right) ranks; None beyond a non-periodic end."""
        left, right = rank - 1, rank + 1
        if self.periodic:
            return left % self.ranks, right % self.ranks
        return (left if left >= 0 else None), (right if right < self.ranks else None)

    def wrap(self, xa: np.ndarray) -> np.ndarray:
        """Coordinates along the axis mapped into [lo, lo + length) on a periodic axis, in float32
        as ``kernels.geometry.wrap_periodic`` does it."""
        if not self.periodic:
            return xa
        lo, period = np.float32(self.lo), np.float32(self.length)
        inv = np.float32(1.0 / float(period))
        return xa - np.floor((xa - lo) * inv) * period

    def local_domain(self, domain: Domain, rank: int) -> Domain:
        """The box of ``rank``: its slab and halo along the axis (the global end on a non-periodic
        axis), not periodic there."""
        a = self.axis
        lo, hi, periodic = list(domain.lo), list(domain.hi), list(domain.periodic)
        slab_lo, slab_hi = self.bounds(rank)
        left, right = self.neighbours(rank)
        lo[a] = slab_lo - self.halo if left is not None else domain.lo[a]
        hi[a] = slab_hi + self.halo if right is not None else domain.hi[a]
        periodic[a] = False
        return Domain(lo=tuple(lo), hi=tuple(hi), periodic=tuple(periodic))


def plan_slabs(domain: Domain, dim: int, support: float, ranks: int, axis=None, skin: float = SKIN) -> Slabs:
    """Slabs of ``domain`` for ``ranks`` ranks along ``axis`` (0, 1, 2 or None: the longest axis).
    Each slab must be at least one halo (r_c (1 + skin)) wide, so that halos and migrations only
    reach the nearest neighbours; otherwise a ``ParameterError`` says how many ranks fit."""
    length = np.asarray(domain.hi, dtype=np.float64) - np.asarray(domain.lo, dtype=np.float64)
    if axis is None:
        axis = int(np.argmax(length[:dim]))
    if not (isinstance(axis, int) and 0 <= axis < dim):
        name = "xyz"[axis] if axis in (0, 1, 2) else repr(axis)
        raise ParameterError(f"--split-axis {name}: allowed: one of {', '.join('xyz'[:dim])} (a {dim}D run)")
    if not (isinstance(ranks, int) and ranks >= 1):
        raise ParameterError(f"--ranks {ranks!r}: allowed: an integer >= 1")
    halo = support * (1 + skin)
    fit = int(math.floor(length[axis] / halo * (1 + 1e-12)))
    name = "xyz"[axis]
    if ranks > 1 and ranks > fit:
        kind = "periodic" if domain.periodic[axis] else "non-periodic"
        raise ParameterError(
            f"--ranks {ranks}: slabs along {name} ({kind}, {length[axis]:.6g} m long) would be "
            f"{length[axis] / ranks:.6g} m wide, less than the halo r_c (1 + skin) = {halo:.6g} m; "
            f"allowed: --ranks <= {max(fit, 1)} along {name}"
            + (f" (or --split-axis {'xyz'[int(np.argmax(length[:dim]))]}, the longest)" if fit < ranks else ""))
    return Slabs(axis=axis, ranks=ranks, lo=float(domain.lo[axis]), length=float(length[axis]),
                 periodic=bool(domain.periodic[axis]), halo=halo * (1 + HALO_MARGIN))


# --- packing fields into one float32 message -------------------------------------------------------

def pack(host: dict, names, rows=slice(None)) -> np.ndarray:
    """The named fields of ``host`` at ``rows`` as one (k, width) float32 array (int32 fields
    bit for bit)."""
    cols = []
    for name in names:
        a = np.asarray(host[name][rows])
        a = a.reshape(len(a), FIELDS[name][2])
        cols.append(a.view(np.float32) if a.dtype == np.int32 else a.astype(np.float32, copy=False))
    return np.ascontiguousarray(np.concatenate(cols, axis=1))


def unpack(buf: np.ndarray, names) -> dict:
    """Inverse of ``pack``."""
    out, c = {}, 0
    for name in names:
        _, ntype, comps = FIELDS[name]
        col = np.ascontiguousarray(buf[:, c:c + comps])
        c += comps
        col = col.view(ntype) if ntype == np.int32 else col
        out[name] = col if comps > 1 else col[:, 0].copy()
    return out


def width_of(names) -> int:
    return sum(FIELDS[name][2] for name in names)


# first columns of x and x_built in a message of every primary field: shifted across the seam
POSITION_COLUMNS = tuple(width_of(list(PRIMARY)[:list(PRIMARY).index(name)]) for name in ("x", "x_built"))


def concat(parts, names) -> dict:
    return {name: np.concatenate([p[name] for p in parts]) for name in names}


# --- one rank's slab ---------------------------------------------------------------------------

class SlabSolver:
    """The particles of one rank: ``owned`` particles first, halo copies after, stepped with the
    ordinary ``Solver`` passes (a new ``Solver`` per list build, as the particle count changes)."""

    def __init__(self, comm, slabs: Slabs, cfg, domain: Domain, device: str, calibration: tuple):
        self.comm, self.slabs, self.cfg, self.device, self.calibration = comm, slabs, cfg, device, calibration
        self.rank = comm.Get_rank()
        self.left, self.right = slabs.neighbours(self.rank)
        self.domain = slabs.local_domain(domain, self.rank)
        self.fault = wp.zeros(4, dtype=wp.int32, device=device)  # (flag, step, id, criterion), kept across builds
        self.received = 0  # particles migrated in from neighbours, over the run
        self.state = self.solver = None
        self.owned = 0

    # messages: direction 0 sends to the right and receives from the left, direction 1 the reverse
    def _peers(self, d: int) -> tuple:
        from mpi4py import MPI

        dest, source = (self.right, self.left) if d == 0 else (self.left, self.right)
        return (MPI.PROC_NULL if dest is None else dest), (MPI.PROC_NULL if source is None else source)

    def _sendrecv(self, rows: np.ndarray, d: int, width: int, count=None) -> np.ndarray:
        """Send ``rows`` in direction d and receive the neighbour's (``count`` rows, or as many as it says)."""
        from mpi4py import MPI

        dest, source = self._peers(d)
        if count is None:
            got = np.zeros(1, dtype=np.int64)
            self.comm.Sendrecv([np.array([len(rows)], dtype=np.int64), MPI.INT64_T], dest, 10 + d,
                               [got, MPI.INT64_T], source, 10 + d)
            count = int(got[0])
        recv = np.empty((count, width), dtype=np.float32)
        self.comm.Sendrecv([rows, MPI.FLOAT], dest, 20 + d, [recv, MPI.FLOAT], source, 20 + d)
        return recv

    def _shift(self, d: int) -> np.ndarray:
        """Added to positions sent in direction d [m]: the period across the seam."""
        shift = np.zeros(3, dtype=np.float32)
        s = self.slabs
        if s.periodic and d == 0 and self.rank == s.ranks - 1:
            shift[s.axis] = -np.float32(s.length)
        if s.periodic and d == 1 and self.rank == 0:
            shift[s.axis] = np.float32(s.length)
        return shift

    def distribute(self, particles: dict, key: str = "x"):
        """Take this rank's particles from global host arrays (every primary field) and build.
        ``key='x_built'`` (a restart) decides ownership and halos by the positions of the last
        list build, and brings x into the same periodic image as x_built."""
        s, a = self.slabs, self.slabs.axis
        host = {name: np.array(particles[name], dtype=PRIMARY[name][1]) for name in PRIMARY}
        host[key][:, a] = s.wrap(host[key][:, a])
        if key == "x_built" and s.periodic:
            images = np.round((host["x_built"][:, a].astype(np.float64) - host["x"][:, a]) / s.length)
            moved = images != 0
            host["x"][moved, a] += (images[moved] * s.length).astype(np.float32)
        mine = s.owner(host[key][:, a]) == self.rank
        self._build({name: v[mine] for name, v in host.items()}, key)

    def rebuild(self):
        """Migrate the particles that left the slab, choose the halo and build the list."""
        s, a = self.slabs, self.slabs.axis
        host = {name: getattr(self.state, name).numpy()[:self.owned].copy() for name in PRIMARY}
        host["x"][:, a] = s.wrap(host["x"][:, a])
        owner = s.owner(host["x"][:, a])
        leave = owner != self.rank
        to_right = leave & (owner == self.right) if self.right is not None else np.zeros_like(leave)
        to_left = leave & ~to_right  # a slab is wider than the skin: leavers are in a neighbour's slab
        width = width_of(PRIMARY)
        arrived = [self._sendrecv(pack(host, PRIMARY, to_right), 0, width),
                   self._sendrecv(pack(host, PRIMARY, to_left), 1, width)]
        self.received += sum(len(r) for r in arrived)
        stay = {name: v[~leave] for name, v in host.items()}
        own = concat([stay] + [unpack(r, PRIMARY) for r in arrived], PRIMARY)
        self._build(own, "x")

    def _build(self, own: dict, key: str):
        """Order the owned particles by cell (then id), exchange the halo, make the Solver and
        its Verlet list (from ``key`` positions: x, or x_built on a restart)."""
        s, a = self.slabs, self.slabs.axis
        cells = np.floor((own[key].astype(np.float64) - np.asarray(self.domain.lo)) / s.halo).astype(np.int64)
        order = np.lexsort((own["pid"], cells[:, 2], cells[:, 1], cells[:, 0]))
        own = {name: v[order] for name, v in own.items()}
        self.owned = len(own["x"])
        slab_lo, slab_hi = s.bounds(self.rank)
        xa = own[key][:, a].astype(np.float64)
        bands = [xa >= slab_hi - s.halo, xa < slab_lo + s.halo]  # sent right (d = 0), left (d = 1)
        self.send = []
        halo = []
        width = width_of(PRIMARY)
        for d, band in enumerate(bands):
            dest = (self.right, self.left)[d]
            rows = np.nonzero(band)[0].astype(np.int32) if dest is not None else np.zeros(0, dtype=np.int32)
            buf = pack(own, PRIMARY, rows)
            for col in POSITION_COLUMNS:
                buf[:, col:col + 3] += self._shift(d)
            self.send.append((wp.array(rows, dtype=wp.int32, device=self.device), self._shift(d)))
            halo.append(unpack(self._sendrecv(buf, d, width), PRIMARY))
        self.recv = [(self.owned, len(halo[0]["x"])), (self.owned + len(halo[0]["x"]), len(halo[1]["x"]))]
        self.state = ParticleState.from_numpy(concat([own] + halo, PRIMARY), self.device)
        self.solver = Solver(self.state, self.cfg, self.domain, self.device, reorder=False, graph=False, skin=SKIN)
        self.solver.calibrate(*self.calibration)
        self.solver.build_neighbours(sort=False, from_built=key == "x_built")
        self._scratch = {}

    def _rows(self, name: str, d: int) -> np.ndarray:
        """Host copy of field ``name`` at the rows sent in direction d (on the CPU straight from the
        arrays, which are host memory; on a GPU gathered there first)."""
        rows, _ = self.send[d]
        src = getattr(self.state, name)
        if not wp.get_device(self.device).is_cuda:
            return src.numpy()[rows.numpy()]
        if (name, d) not in self._scratch:
            self._scratch[name, d] = wp.empty(rows.shape[0], dtype=src.dtype, device=self.device)
        if rows.shape[0]:
            wp.launch(gather, dim=rows.shape[0], inputs=[src, rows, self._scratch[name, d]], device=self.device)
        return self._scratch[name, d].numpy()

    def forward(self, names):
        """Refresh the halo copies' ``names`` from their owners (positions shifted across the seam)."""
        for d in (0, 1):
            buf = pack({name: self._rows(name, d) for name in names}, names)
            if "x" in names:
                col = width_of(names[:names.index("x")])
                buf[:, col:col + 3] += self.send[d][1]
            offset, count = self.recv[d]
            got = unpack(self._sendrecv(buf, d, width_of(names), count), names)
            for name in names if count else ():
                getattr(self.state, name)[offset:offset + count].assign(got[name])

    def _kick(self):
        s, sv = self.state, self.solver
        wp.launch(fluid.kick, dim=self.owned, device=self.device,
                  inputs=[s.v, s.v_carry, s.a, s.phase, sv.phase_solid, sv.clock_dt, sv.clock_step, s.pid, self.fault])

    def number_density(self):
        """n, rho, P of owned particles, copied to the halo; then P of the walls from them."""
        self.solver.number_density()
        self.forward(("n", "rho", "p"))
        if self.solver.terms.walls:
            self.solver.wall_pressure()
            self.forward(("p",))

    def initialise(self, dt: float):
        """Forces at t = 0 (noise of step -1), as ``Solver.initialise``."""
        self.solver.set_clock(dt, -1)
        self.number_density()
        self.solver.acceleration()

    def step(self, dt: float, step: int):
        """One kick-drift-kick step of dt [s] with index ``step``."""
        s, sv = self.state, self.solver
        sv.set_clock(dt, step)
        self._kick()
        wp.launch(fluid.drift, dim=self.owned, device=self.device,
                  inputs=[s.x, s.v, sv.clock_dt, sv.clock_step, sv.box, s.x_built, 0.5 * SKIN * self.cfg.support,
                          s.pid, self.fault])
        self.forward(("x", "v", "conc"))
        self.number_density()
        sv.acceleration()
        self._kick()
        if sv.terms.diffusion:
            wp.launch(fluid.euler_step, dim=self.owned, device=self.device,
                      inputs=[s.conc, s.dcdt, s.phase, sv.phase_solid, sv.clock_dt])

    def advance(self, dt: float, first_step: int, count: int):
        """``count`` steps of dt [s] from ``first_step``; a list build (with migration) at the
        check points where a particle of any rank has moved more than the trigger
        (``Solver.list_schedule``), as in the one-rank run."""
        from mpi4py import MPI

        every, trigger = self.solver.list_schedule(dt)
        for step in range(first_step, first_step + count):
            if step % every == 0:
                s, sv = self.state, self.solver
                if self.comm.allreduce(sv.verlet.moved(s.x, s.x_built, trigger, self.owned), op=MPI.MAX):
                    self.check()  # a broken step must not migrate
                    self.rebuild()
            self.step(dt, step)

    def check(self):
        """Raise ``InstabilityError`` on every rank if a kernel on any rank recorded a fault."""
        from mpi4py import MPI

        faults = np.zeros((self.slabs.ranks, 4), dtype=np.int32)
        self.comm.Allgather([self.fault.numpy(), MPI.INT32_T], [faults, MPI.INT32_T])
        bad = np.nonzero(faults[:, 0])[0]
        if len(bad):
            _, step, pid, code = faults[bad[0]]
            raise InstabilityError(f"unstable at step {step}: particle {pid}: {fluid.FAULT_NAMES[code]}")

    def gather(self, names, wrap=False) -> dict | None:
        """Global host arrays of ``names`` over all ranks, in id order, on rank 0 (None elsewhere);
        ``wrap`` maps positions into the global box along the split axis (output frames)."""
        from mpi4py import MPI

        host = {name: getattr(self.state, name).numpy()[:self.owned] for name in names}
        if wrap:
            host["x"] = host["x"].copy()
            host["x"][:, self.slabs.axis] = self.slabs.wrap(host["x"][:, self.slabs.axis])
        rows = pack(host, names)
        width = rows.shape[1]
        counts = np.zeros(self.slabs.ranks, dtype=np.int64)
        self.comm.Gather([np.array([self.owned], dtype=np.int64), MPI.INT64_T], [counts, MPI.INT64_T], root=0)
        if self.rank != 0:
            self.comm.Gatherv([rows, MPI.FLOAT], None, root=0)
            return None
        out = np.empty((int(counts.sum()), width), dtype=np.float32)
        displ = np.concatenate([[0], np.cumsum(counts)[:-1]]) * width
        self.comm.Gatherv([rows, MPI.FLOAT], [out, counts * width, displ, MPI.FLOAT], root=0)
        return sorted_by_id(unpack(out, names))


def calibrate(comm, setup, device: str) -> tuple:
    """(n0 [1/m^d], viscous moment) of ``Solver.lattice_calibration`` on the global initial lattice,
    computed on rank 0 and broadcast."""
    from mpi4py import MPI

    values = np.zeros(2, dtype=np.float64)
    if comm.Get_rank() == 0:
        solver = Solver(ParticleState.from_numpy(setup.particles, device), setup.fluid, setup.domain, device,
                        graph=False)
        values[:] = solver.lattice_calibration()
    comm.Bcast([values, MPI.DOUBLE], root=0)
    return float(values[0]), float(values[1])


FRAME_NAMES = ("x", "v", "rho", "p", "n", "conc", "phase", "pid")


def run_distributed(scenario, overrides=None, *, comm, out_dir="runs", device=None, restart=None, stop_step=None,
                    checkpoint_every=1000, quiet=False, log=print, split_axis=None) -> RunResult:
    """``warpsph.run.run`` over the ranks of ``comm``, one slab each (``split_axis``: 0, 1, 2 or
    None for the longest axis). Every rank returns; only rank 0's result holds ``final`` and
    ``results``."""
    rank = comm.Get_rank()
    log = log if rank == 0 else (lambda *_: None)
    params = resolve(scenario.params, overrides)
    if scenario.runner is not None:
        raise ParameterError(f"scenario {scenario.name!r} is not a particle flow (it has its own runner); "
                             "it runs on one rank only")
    if restart is not None:
        arrays, start_step, _, saved = read_checkpoint(restart)
        now = json.loads(json.dumps(params))
        if saved != now:
            changed = sorted(k for k in now if saved.get(k) != now[k])
            raise ParameterError(f"restart: parameters differ from the checkpoint's: {', '.join(changed)}")
    setup = scenario.setup(params)
    if setup.fluid.density != "summation":
        raise ParameterError(f"density = {setup.fluid.density!r}: several ranks support only density = summation")
    check_initial_state(setup.particles)
    dt_max, limit = choose_dt(setup)
    plan = schedule(setup.t_out, dt_max)
    total = sum(n for _, _, n in plan)
    slabs = plan_slabs(setup.domain, setup.fluid.dim, setup.fluid.support, comm.Get_size(), split_axis)
    device = rank_device(comm, device)
    calibration = calibrate(comm, setup, device)
    phase = np.asarray(setup.particles.get("phase", np.zeros(len(setup.particles["x"]), dtype=np.int32)))
    mass = (setup.fluid.densities()[phase] / calibration[0]).astype(np.float32)
    meta = {"version": __version__, "device": device, "device_name": wp.get_device(device).name,
            "scenario": scenario.name, "seed": int(params.get("seed", 0)), "kT": float(params.get("kT", 0.0)),
            "phase_solid": json.dumps(list(setup.fluid.phase_solid)), "ranks": slabs.ranks,
            "split_axis": "xyz"[slabs.axis]}
    engine = SlabSolver(comm, slabs, setup.fluid, setup.domain, device, calibration)
    if restart is None:
        initial = ParticleState.from_numpy(setup.particles, "cpu").to_numpy(list(PRIMARY))
        initial["mass"][:] = mass
        engine.distribute(initial, "x")
        engine.initialise(plan[0][1])
        start_step = 0
    else:
        engine.distribute(arrays, "x_built")  # the list the checkpointed run had
        engine.number_density()
    count = len(setup.particles["x"])
    log(f"{scenario.name}: {count} particles on {slabs.ranks} ranks (slabs along {'xyz'[slabs.axis]}, "
        f"{slabs.width:.4g} m wide, halo {slabs.halo:.4g} m), dt = {plan[0][1]:.4g} s "
        f"(set by the {limit} limit {dt_max:.4g} s), {total} steps, device {device} on rank 0")
    path = os.path.join(out_dir, f"{scenario.name}.h5")
    ckpt = os.path.join(out_dir, f"{scenario.name}.checkpoint.h5")

    def save_checkpoint(step, t):
        host = engine.gather(list(PRIMARY))
        if rank == 0:
            write_checkpoint(ckpt, host, step=step, time=t, parameters=params, meta=meta)

    def frame(step, t):
        host = engine.gather(FRAME_NAMES, wrap=True)
        if rank == 0:
            writer.write_frame(step, t, host, setup.fluid.dim)

    writer = None
    if rank == 0:
        writer = H5MDWriter(path, parameters=params, meta=meta, domain=setup.domain, dim=setup.fluid.dim,
                            mass=mass if restart is None
                            else sorted_by_id(arrays)["mass"], resume=restart is not None)
    if restart is None:
        frame(0, 0.0)
        save_checkpoint(0, 0.0)
    elif rank == 0:
        writer.truncate_after(start_step)

    progress = Progress(total, count, quiet or rank != 0)
    t0 = wallclock.perf_counter()
    step, t = start_step, 0.0
    try:
        for chunk in step_chunks(plan, start_step, stop_step, checkpoint_every):
            if chunk is None:
                raise StopIteration
            dt, first, count, t, interval_end = chunk
            engine.advance(dt, first, count)
            step = first + count
            engine.check()
            if step % checkpoint_every == 0:
                save_checkpoint(step, t)
                if rank == 0:
                    writer.set_status("running", checkpoint=os.path.abspath(ckpt), checkpoint_step=step)
            progress(step, t, start_step)
            if interval_end:
                frame(step, t)
    except StopIteration:
        engine.check()
        save_checkpoint(step, t)
        final = engine.gather(list(PRIMARY))
        if rank == 0:
            writer.set_status("stopped", checkpoint=os.path.abspath(ckpt), checkpoint_step=step)
            writer.close(complete=False)
        return RunResult(path + ".part", ckpt, {}, step, wallclock.perf_counter() - t0, final or {})
    except InstabilityError as exc:
        if rank == 0:
            writer.set_status("unstable", error=str(exc))
            writer.close(complete=False)
        raise InstabilityError(f"{exc}; last good checkpoint: {ckpt if os.path.exists(ckpt) else 'none'}") from None
    progress.done()
    wall = wallclock.perf_counter() - t0
    final = engine.gather(list(PRIMARY))
    save_checkpoint(step, t)
    received = np.zeros(1, dtype=np.int64)
    from mpi4py import MPI

    comm.Reduce([np.array([engine.received], dtype=np.int64), MPI.INT64_T], [received, MPI.INT64_T], root=0)
    results = {}
    if rank == 0:
        writer.set_status("running", checkpoint=os.path.abspath(ckpt), checkpoint_step=step, wall_time=wall,
                          migrated=int(received[0]))
        if scenario.analyse is not None:
            writer.flush()
            results = scenario.analyse(params, writer.f)
            writer.write_observables(results)
        writer.close(complete=True)
    log(f"{scenario.name}: {step} steps in {wall:.2f} s on {slabs.ranks} ranks "
        f"({step * count / max(wall, 1e-9):.3g} particle-steps/s), {int(received[0])} particle migrations")
    return RunResult(path, ckpt, results, step, wall, final or {})


# --- ensembles ---------------------------------------------------------------------------------

def ensemble(scenario, overrides=None, *, comm, realisations: int, out_dir="runs", device=None, quiet=False,
             log=print) -> dict | None:
    """``realisations`` independent runs of ``scenario`` with seeds seed + k (k = 0, 1, ...), shared
    round-robin over the ranks, each in ``out_dir/realisation_k``. Rank 0 writes
    ``out_dir/NAME.ensemble.h5``: every numeric result per realisation, its mean and standard error
    (sample standard deviation / sqrt(N)); it returns {name: (mean, stderr)}, the others None."""
    from mpi4py import MPI

    rank, size = comm.Get_rank(), comm.Get_size()
    if "seed" not in scenario.params:
        raise ParameterError(f"--ensemble: scenario {scenario.name!r} has no 'seed' parameter; its runs "
                             "would all be the same")
    if not (isinstance(realisations, int) and realisations >= size):
        raise ParameterError(f"--ensemble {realisations!r}: allowed: an integer >= the number of ranks ({size})")
    params = resolve(scenario.params, overrides)  # bad input stops every rank before any work
    device = rank_device(comm, device)
    mine = list(range(rank, realisations, size))
    results = []
    for k in mine:
        res = run(scenario, {**(overrides or {}), "seed": params["seed"] + k},
                  out_dir=os.path.join(out_dir, f"realisation_{k}"), device=device, quiet=True,
                  log=log if rank == 0 and not quiet else (lambda *_: None))
        results.append({key: np.asarray(v, dtype=np.float64) for key, v in res.results.items()
                        if np.asarray(v).dtype.kind in "biuf"})
    keys = sorted(results[0])
    counts = np.array([len(range(r, realisations, size)) for r in range(size)], dtype=np.int64)
    order = np.concatenate([np.arange(r, realisations, size) for r in range(size)])
    table = {}
    for key in keys:
        local = np.stack([r[key].ravel() for r in results])
        width = local.shape[1]
        out = np.empty((realisations, width)) if rank == 0 else None
        displ = np.concatenate([[0], np.cumsum(counts)[:-1]]) * width
        comm.Gatherv([np.ascontiguousarray(local), MPI.DOUBLE],
                     [out, counts * width, displ, MPI.DOUBLE] if rank == 0 else None, root=0)
        if rank == 0:
            values = np.empty_like(out)
            values[order] = out
            table[key] = values.reshape((realisations,) + results[0][key].shape)
    if rank != 0:
        return None
    summary = {key: (v.mean(axis=0), v.std(axis=0, ddof=1) / np.sqrt(realisations) if realisations > 1
                     else np.full(v.shape[1:], np.nan)) for key, v in table.items()}
    path = os.path.join(out_dir, f"{scenario.name}.ensemble.h5")
    os.makedirs(out_dir, exist_ok=True)
    with h5py.File(atomic_path(path), "w") as f:
        f.attrs.update({"json": json.dumps(params, sort_keys=True), "version": __version__,
                        "scenario": scenario.name, "realisations": realisations, "ranks": size})
        f.create_dataset("seed", data=params["seed"] + np.arange(realisations))
        for key, v in table.items():
            f.create_dataset(f"realisations/{key}", data=v)
            f.create_dataset(f"mean/{key}", data=summary[key][0])
            f.create_dataset(f"stderr/{key}", data=summary[key][1])
    os.replace(atomic_path(path), path)
    log(f"wrote {path}")
    return summary


def relaunch(ranks: int, argv) -> int:
    """Run this command line again under ``mpirun -n ranks``; its exit status."""
    cmd = mpirun_command(ranks) + [sys.executable, "-m", "warpsph.cli"] + list(argv)
    return subprocess.call(cmd)
