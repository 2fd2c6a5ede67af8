"""One MPI rank's part of a run: the decomposition a ``Solver`` takes on several ranks.

A rank keeps the particles of its slab first (owned, sorted by cell, then id), followed by halo
copies of its neighbours' particles within the Verlet-list radius r_list of its slab edges.
Schedule (LAMMPS-like): at the check points of the one-rank run each rank looks for an owned
particle moved more than the trigger since the last build; if any rank has one, all rebuild:
particles that left their slab *migrate* to the neighbour (positions wrapped across the seam),
the halo set is chosen and sent with every primary field, and the list is built over owned and
halo particles. Between builds the same halo set is refreshed by the step plan's exchanges
(warpsph.solver): x, v, C after the drift, n, rho, P after the density pass, P after the walls'
pass. A particle j within r_c of an owned particle i at any step was within r_list of it at the
build (neither moved more than skin/2: the drift checks), so the halo chosen at the build stays
complete.

Random stresses are keyed by persistent ids, so they are the same on any number of ranks; sums
run in another order, so states agree to float32 rounding, not bit for bit. Output: rank 0
gathers the particles (id order), so checkpoints hold global arrays and continue on any number
of ranks.
"""

import json

import numpy as np
import warp as wp

from warpsph.neighbours import gather
from warpsph.parallel.decomposition import concat, pack, position_columns, unpack, width_of
from warpsph.parallel.whole import sorted_by_id
from warpsph.state import State


class SlabHalo:
    """The slab of rank ``comm.Get_rank()`` of ``slabs`` (decomposition.Slabs), for a model's
    ``fields`` on ``device``."""

    sorts = True  # the owned particles are sorted by cell here, on the host, at every build
    exchanges = True

    def __init__(self, comm, slabs, fields, domain, device: str):
        self.comm, self.slabs, self.device = comm, slabs, device
        self.fields = {f.name: f for f in fields}
        self.primary = [f for f in fields if f.primary]
        self.rank = comm.Get_rank()
        self.left, self.right = slabs.neighbours(self.rank)
        self.domain = slabs.local_domain(domain, self.rank)
        self.received = 0  # particles migrated in from neighbours, over the run
        self.count = 0  # owned particles
        self.send, self.recv, self._scratch = [], [], {}

    def local_domain(self, domain):
        return self.domain

    def owned(self, solver) -> int:
        return self.count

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

    def distribute(self, particles: dict, key: str = "x") -> State:
        """This rank's particles from global host arrays (every primary field), with their halo.
        ``key='x_built'`` (a restart) decides ownership and halos by the positions of the last
        list build, and brings x into the same periodic image as x_built."""
        s, a = self.slabs, self.slabs.axis
        host = {f.name: np.array(particles[f.name], dtype=particles[f.name].dtype) for f in self.primary}
        host[key][:, a] = s.wrap(host[key][:, a])
        if key == "x_built" and s.periodic:
            images = np.round((host["x_built"][:, a].astype(np.float64) - host["x"][:, a]) / s.length)
            moved = images != 0
            host["x"][moved, a] += (images[moved] * s.length).astype(np.float32)
        mine = s.owner(host[key][:, a]) == self.rank
        return self._arrange({name: v[mine] for name, v in host.items()}, key)

    def redistribute(self, solver) -> bool:
        """At a list build: migrate the particles that left the slab, choose the halo, give the
        solver the new state."""
        s, a = self.slabs, self.slabs.axis
        host = {f.name: getattr(solver.state, f.name).numpy()[:self.count].copy() for f in self.primary}
        host["x"][:, a] = s.wrap(host["x"][:, a])
        owner = s.owner(host["x"][:, a])
        leave = owner != self.rank
        to_right = leave & (owner == self.right) if self.right is not None else np.zeros_like(leave)
        to_left = leave & ~to_right  # a slab is wider than the skin: leavers are in a neighbour's slab
        width = width_of(self.primary)
        arrived = [self._sendrecv(pack(host, self.primary, to_right), 0, width),
                   self._sendrecv(pack(host, self.primary, to_left), 1, width)]
        self.received += sum(len(r) for r in arrived)
        stay = {name: v[~leave] for name, v in host.items()}
        solver.set_state(self._arrange(concat([stay] + [unpack(r, self.primary) for r in arrived], host), "x"))
        return True

    def _arrange(self, own: dict, key: str) -> State:
        """Order the owned particles by cell (then id), exchange the halo, make the state (halo
        bands by ``key`` positions: x, or x_built on a restart)."""
        s, a = self.slabs, self.slabs.axis
        cells = np.floor((own[key].astype(np.float64) - np.asarray(self.domain.lo)) / s.halo).astype(np.int64)
        order = np.lexsort((own["pid"], cells[:, 2], cells[:, 1], cells[:, 0]))
        own = {name: v[order] for name, v in own.items()}
        self.count = len(own["x"])
        slab_lo, slab_hi = s.bounds(self.rank)
        xa = own[key][:, a].astype(np.float64)
        bands = [xa >= slab_hi - s.halo, xa < slab_lo + s.halo]  # sent right (d = 0), left (d = 1)
        self.send, halo = [], []
        width = width_of(self.primary)
        for d, band in enumerate(bands):
            dest = (self.right, self.left)[d]
            rows = np.nonzero(band)[0].astype(np.int32) if dest is not None else np.zeros(0, dtype=np.int32)
            buf = pack(own, self.primary, rows)
            for col in position_columns(self.primary):
                buf[:, col:col + 3] += self._shift(d)
            self.send.append((wp.array(rows, dtype=wp.int32, device=self.device), self._shift(d)))
            halo.append(unpack(self._sendrecv(buf, d, width), self.primary))
        self.recv = [(self.count, len(halo[0]["x"])), (self.count + len(halo[0]["x"]), len(halo[1]["x"]))]
        self._scratch = {}
        fields = tuple(self.fields.values())
        return State.from_numpy(fields, concat([own] + halo, own), self.device)

    def _rows(self, state, name: str, d: int) -> np.ndarray:
        """Host copy of field ``name`` at the rows sent in direction d (on the CPU straight from the
        arrays, which are host memory; on a GPU gathered there first)."""
        rows, _ = self.send[d]
        src = getattr(state, name)
        if not wp.get_device(self.device).is_cuda:
            return src.numpy()[rows.numpy()]
        if (name, d) not in self._scratch:
            self._scratch[name, d] = wp.empty(rows.shape[0], dtype=src.dtype, device=self.device)
        if rows.shape[0]:
            wp.launch(gather, dim=rows.shape[0], inputs=[src, rows, self._scratch[name, d]], device=self.device)
        return self._scratch[name, d].numpy()

    def exchange(self, solver, names):
        """Refresh the halo copies' ``names`` from their owners (positions shifted across the seam)."""
        fields = [self.fields[n] for n in names]
        for d in (0, 1):
            buf = pack({f.name: self._rows(solver.state, f.name, d) for f in fields}, fields)
            if "x" in names:
                col = width_of(fields[:list(names).index("x")])
                buf[:, col:col + 3] += self.send[d][1]
            offset, count = self.recv[d]
            got = unpack(self._sendrecv(buf, d, width_of(fields), count), fields)
            for name in names if count else ():
                getattr(solver.state, name)[offset:offset + count].assign(got[name])

    def any(self, flag: bool) -> bool:
        """True on every rank when ``flag`` is true on one."""
        from mpi4py import MPI

        return bool(self.comm.allreduce(bool(flag), op=MPI.LOR))

    def faults(self, fault: np.ndarray) -> np.ndarray:
        """Every rank's fault record, (ranks, 5)."""
        from mpi4py import MPI

        out = np.zeros((self.slabs.ranks, 5), dtype=np.int32)
        self.comm.Allgather([np.ascontiguousarray(fault, dtype=np.int32), MPI.INT32_T], [out, MPI.INT32_T])
        return out

    def gather(self, solver, names, wrap: bool = False) -> dict | None:
        """Global host arrays of ``names`` over all ranks, in id order, on rank 0 (None elsewhere);
        ``wrap`` maps positions into the global box along the split axis (output frames)."""
        from mpi4py import MPI

        fields = [self.fields[n] for n in names]
        host = {name: getattr(solver.state, name).numpy()[:self.count] for name in names}
        if wrap and "x" in host:
            host["x"] = host["x"].copy()
            host["x"][:, self.slabs.axis] = self.slabs.wrap(host["x"][:, self.slabs.axis])
        rows = pack(host, fields)
        width = rows.shape[1]
        counts = np.zeros(self.slabs.ranks, dtype=np.int64)
        self.comm.Gather([np.array([self.count], dtype=np.int64), MPI.INT64_T], [counts, MPI.INT64_T], root=0)
        if self.rank != 0:
            self.comm.Gatherv([rows, MPI.FLOAT], None, root=0)
            return None
        out = np.empty((int(counts.sum()), width), dtype=np.float32)
        displ = np.concatenate([[0], np.cumsum(counts)[:-1]]) * width
        self.comm.Gatherv([rows, MPI.FLOAT], [out, counts * width, displ, MPI.FLOAT], root=0)
        return sorted_by_id(unpack(out, fields))

    def broadcast(self, values: dict) -> dict:
        """Rank 0's ``values`` (a dict of numbers) on every rank, as JSON."""
        text = json.dumps(values if self.rank == 0 else None).encode()
        size = np.array([len(text)], dtype=np.int64)
        self.comm.Bcast(size, root=0)
        buf = np.frombuffer(text, dtype=np.uint8).copy() if self.rank == 0 else np.empty(int(size[0]), dtype=np.uint8)
        self.comm.Bcast(buf, root=0)
        return json.loads(buf.tobytes().decode())

    def migrations(self) -> int:
        """Particles migrated between ranks over the run, summed over the ranks (on every rank)."""
        return int(self.comm.allreduce(self.received))
