"""Neighbour search: cells with periodic axes, the sort of the particles into them, and Verlet
lists built from the sorted cells, or (list-free) the cells themselves.

The cells are those of a ``wp.HashGrid`` of unit cells over positions in *cell units*,
``q_a = (x_a - lo_a) / w_a``: cell floor(q) wrapped modulo ``dims`` per axis, numbered z slowest
and x fastest. One cell width ``w_a >= r / 2`` (r the search radius) per axis is chosen so that
every periodic length is a whole number of cells, ``L_a = dims_a * w_a``; the wrap makes a
search near one periodic face visit the cells at the opposite face, and the pair distance is
the minimum image (``kernels.geometry.minimum_image``). Non-periodic axes get ``w_a = r / 2`` and
enough cells that the wrap never aliases a real neighbour. A search spans at most 5 cells per
axis: in 3D a cube of (5/2 r)^3 instead of (3 r)^3 with cells of width r, 0.58 of the candidates.

The places are sorted by cell (``NeighbourGrid.sort_places``; the particles themselves where
they were just sorted into cell order), and a search visits them a row of cells at a time
(``kernels.passes.row_of_cells``): the cells along x of one (y, z) that come within the radius,
one or two ranges of places, where a HashGrid query steps through all 125 cells of its cube,
hashing each. The order is the query's: rows z, y, x, each cell's particles by place.

The SPH passes do not search the cells: they walk a Verlet list of every particle within
``r_c + skin``, with particles sorted into cell order at each build. The list is valid while no
particle has moved more than skin / 2 since the build (checked in the drift); the solver
rebuilds it when ``moved_beyond`` finds a particle past a shorter trigger. Lists are stored
column-major, ``nbr[k, c]`` for particle (or cluster of particles) c, so that the threads of a
warp read their k-th neighbours from one cache line. The sort orders the particles by (cell,
id): the order is a function of the positions at the build and the ids, and a restart that
sorts by the positions of the last build continues the run bit for bit.

Without lists (``CellList``), a pass visits the particles of the cells within ``r_c + skin`` of
a particle's position at the last build, row by row in place order: the order of the list's
build, so that every sum over neighbours is the one a list gives, bit for bit.

A batched ensemble (several members, each a run of its own seed, in one state) numbers each
member's cells apart (``cell_key``: member C + cell, C the cells of one member): a search visits
only its own member's particles, each member wraps on its own periodic box, and the members may
overlap in space. Each member keeps the list builds and the particle order of its run alone:
the lists, and the sort into cells, are redone only for the members whose particles moved past
the trigger (``rebuild``), and each member's particles keep their own range of the state.
"""

import math
from typing import Any

import numpy as np
import warp as wp

from warpsph.kernels.geometry import PeriodicBox, Cells, cell_index, cell_of, farther_than, minimum_image
from warpsph.kernels.passes import NeighbourCells, NeighbourList, load_vec4, row_of_cells, search_start

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

CELLS_PER_RADIUS = 2  # grid cells per search radius along each axis
PID_BITS = 31  # ids are int32 >= 0
# a list that outgrows its capacity gets this much room over the longest: a run's first build, on a
# lattice, finds about 0.9 of the longest list its disordered flow will need (1.1 regrew within 20
# steps of the 3D box, a second build and a new CUDA graph of the step)
LIST_HEADROOM = 1.25


@wp.func
def cell_key(x: wp.vec3, i: int, member: wp.array(dtype=wp.int32), cells: Cells) -> int:
    """member_i C + (cell of x), C the number of cells (``member`` empty: member 0)."""
    c = cell_index(cell_of(x, cells), cells)
    if member.shape[0] > 0:
        c += member[i] * cells.dims[0] * cells.dims[1] * cells.dims[2]
    return c


@wp.kernel
def sort_keys(x: wp.array(dtype=wp.vec3), pid: wp.array(dtype=wp.int32), member: wp.array(dtype=wp.int32),
              cells: Cells, keys: wp.array(dtype=wp.int64), places: wp.array(dtype=wp.int32)):
    """The key of particle i: (member, cell of x_i, pid_i), ordered lexicographically; ``member``
    empty: member 0."""
    i = wp.tid()
    keys[i] = (wp.int64(cell_key(x[i], i, member, cells)) << wp.int64(PID_BITS)) | wp.int64(pid[i])
    places[i] = i


@wp.kernel
def keep_built(x: wp.array(dtype=wp.vec3), member: wp.array(dtype=wp.int32), rebuild: wp.array(dtype=wp.int32),
               x_built: wp.array(dtype=wp.vec3)):
    """x_built_i = x_i for the particles of the members rebuilt (all where ``member`` is empty)."""
    i = wp.tid()
    if member.shape[0] == 0 or rebuild[member[i]] != 0:
        x_built[i] = x[i]


@wp.func
def place(places: wp.array(dtype=wp.int32), k: int) -> int:
    """places[k], or k where ``places`` is empty."""
    if places.shape[0] > 0:
        return places[k]
    return k


@wp.kernel
def cell_starts(x: wp.array(dtype=wp.vec3), places: wp.array(dtype=wp.int32), member: wp.array(dtype=wp.int32),
                cells: Cells, start: wp.array(dtype=wp.int32)):
    """start[c] = the first k whose place (``places[k]``; k itself where ``places`` is empty) has
    a key (``cell_key`` of x) of c or more, for places sorted by key (start[C] = the particle
    count, C the cells of all members)."""
    k = wp.tid()
    here = start.shape[0] - 1
    if k < x.shape[0]:
        here = cell_key(x[place(places, k)], place(places, k), member, cells)
    before = int(-1)
    if k > 0:
        before = cell_key(x[place(places, k - 1)], place(places, k - 1), member, cells)
    for c in range(before + 1, here + 1):
        start[c] = k


@wp.kernel
def gather(src: wp.array(dtype=Any), order: wp.array(dtype=wp.int32), dst: wp.array(dtype=Any)):
    k = wp.tid()
    dst[k] = src[order[k]]


@wp.kernel
def assign(src: wp.array(dtype=Any), dst: wp.array(dtype=Any)):
    """dst[k] = src[k], as the gather's kernel does it: ``wp.copy`` into a strided view (the
    records' x, n, v and P) runs Warp's generic strided copy, the sort's largest part on a GPU."""
    k = wp.tid()
    dst[k] = src[k]


# the element types of the state's fields (warpsph.terms.base.Field), declared at once: each overload
# a launch adds later rebuilds the whole module (nine builds of it in a fresh run, 2 s each on a CPU)
for _dtype in (float, wp.int32, wp.vec2, wp.vec3):
    wp.overload(gather, {"src": wp.array(dtype=_dtype), "dst": wp.array(dtype=_dtype)})
    wp.overload(assign, {"src": wp.array(dtype=_dtype), "dst": wp.array(dtype=_dtype)})


@wp.kernel
def keep_members(sorted_ids: wp.array(dtype=wp.int32), member: wp.array(dtype=wp.int32),
                 rebuild: wp.array(dtype=wp.int32), order: wp.array(dtype=wp.int32)):
    """order[k]: the particle at place k, in cell order for a member being rebuilt, k itself for
    the others (their order stays that of their last build)."""
    k = wp.tid()
    i = sorted_ids[k]
    order[k] = wp.where(rebuild[member[i]] != 0, i, k)


@wp.kernel
def place_keys(x: wp.array(dtype=wp.vec3), member: wp.array(dtype=wp.int32), cells: Cells,
               keys: wp.array(dtype=wp.int32), places: wp.array(dtype=wp.int32)):
    """The key of place i, ``cell_key`` of x_i, and the place itself: a stable sort of the places
    by key orders them by (member, cell), each cell's places ascending."""
    i = wp.tid()
    keys[i] = cell_key(x[i], i, member, cells)
    places[i] = i


@wp.kernel
def sorted_positions(x: wp.array(dtype=wp.vec3), places: wp.array(dtype=wp.int32), x_sorted: wp.array(dtype=wp.vec4)):
    """x_sorted[k] = (x of place k, 0) (``place``): the candidates' positions in cell order, one
    16-byte load each."""
    k = wp.tid()
    xk = x[place(places, k)]
    x_sorted[k] = wp.vec4(xk[0], xk[1], xk[2], 0.0)


AHEAD = 8  # candidates of a list build whose positions are loaded before any of them is tested
AheadPositions = wp.types.matrix(shape=(AHEAD, 4), dtype=float)


@wp.func
def candidate_positions(x_sorted: wp.array(dtype=wp.vec4), k: int, end: int) -> AheadPositions:
    """The positions of places k .. k + AHEAD - 1 (k < end; those from ``end`` on repeat end - 1's),
    each in one 16-byte load, all issued before any is used."""
    p = AheadPositions()
    p[0] = load_vec4(x_sorted, k)
    final = end - 1
    for u in range(1, wp.static(AHEAD)):
        p[u] = load_vec4(x_sorted, wp.min(k + u, final))
    return p


@wp.func
def listed_before(x: wp.array(dtype=wp.vec3), first: int, m: int, xj: wp.vec3, j: int, radius2: float,
                  box: PeriodicBox) -> bool:
    """True where a member of the cluster before m (first .. m - 1) other than j has j within the
    radius (radius2: its square): that member's list entry is j's."""
    for e in range(first, m):
        if e != j and wp.length_sq(minimum_image(x[e] - xj, box)) < radius2:
            return True
    return False


@wp.func
def list_candidate(p: wp.vec4, k: int, xm: wp.vec3, m: int, first: int, c: int, radius2: float, box: PeriodicBox,
                   places: wp.array(dtype=wp.int32), x: wp.array(dtype=wp.vec3), nbr: wp.array2d(dtype=wp.int32),
                   count: int) -> int:
    """The count of list c after candidate place k (position p): one more where it is within the
    radius (minimum image) of member m, not m itself, and not listed by a member before m
    (``listed_before``; none where first = m), stored while the list has room."""
    if wp.length_sq(minimum_image(xm - wp.vec3(p[0], p[1], p[2]), box)) < radius2:
        j = place(places, k)
        if j != m and not listed_before(x, first, m, wp.vec3(p[0], p[1], p[2]), j, radius2, box):
            if count < nbr.shape[0]:
                nbr[count, c] = j
            return count + 1
    return count


def verlet_list_kernel(clustered: bool):
    """The list build's kernel: for lists of clusters of particles (``clustered``), or compiled for
    one particle per list (K = 1: no loop over a cluster's members, none over those before)."""

    @wp.kernel(name="build_verlet_list_of_clusters" if clustered else "build_verlet_list")
    def build_verlet_list(start: wp.array(dtype=wp.int32), places: wp.array(dtype=wp.int32),
                          x_sorted: wp.array(dtype=wp.vec4), cells: Cells, x: wp.array(dtype=wp.vec3), box: PeriodicBox,
                          radius: float, cluster: int, member: wp.array(dtype=wp.int32),
                          rebuild: wp.array(dtype=wp.int32), nbr: wp.array2d(dtype=wp.int32),
                          nbr_count: wp.array(dtype=wp.int32), x_built: wp.array(dtype=wp.vec3),
                          longest: wp.array(dtype=wp.int32)):
        """The list of cluster c (particles c K ... c K + K - 1, K = ``cluster``): every j within
        ``radius`` (minimum image) of a member other than j, once, added by the first such member
        in the cells' order: rows of cells z, y, then x (``row_of_cells``), each cell's particles
        by place. K = 1: every j != i with |r_ij| < radius. ``places``: the places sorted by
        (member, cell) (empty: the particles are sorted), ``start`` each cell's first among them,
        ``x_sorted`` their positions. ``member`` (batched ensembles, K = 1; empty otherwise): i's
        member, whose cells alone its rows visit; its list is rebuilt only where
        ``rebuild[member]`` is set. ``longest``: the longest list that does not fit ``nbr`` (0
        where all fit). The candidates' positions are loaded ``AHEAD`` at a time, before any of
        them is tested (``candidate_positions``): a store into the list may alias them for the
        compiler, which issues no load of a later candidate before an earlier one's store, and the
        build waited on each load (bench/NOTES.md: 4% off a build at 1e6, 8% at 1e7, 69a105f)."""
        c = wp.tid()
        first = c * cluster
        first_cell = int(0)
        if member.shape[0] > 0:
            group = member[first]
            if rebuild[group] == 0:
                return
            first_cell = group * cells.dims[0] * cells.dims[1] * cells.dims[2]
        last = first + 1
        if wp.static(clustered):
            last = wp.min(first + cluster, x.shape[0])
        radius2 = radius * radius  # squared distances: no root per candidate
        count = int(0)
        for m in range(first, last):
            xm = x[m]
            earliest = m  # the members before m whose lists come first: none for K = 1
            if wp.static(clustered):
                earliest = first
            q = wp.cw_mul(xm - cells.lo, cells.inv_width)  # m's place in cell units
            low = search_start(q, cells)
            for dz in range(cells.span[2]):
                for dy in range(cells.span[1]):
                    row = row_of_cells(start, first_cell, q, low, dy, dz, cells)
                    for part in range(2):  # the row's two ranges of places (it wraps at most once)
                        k = wp.where(part == 0, row[0], row[2])
                        end = k + wp.where(part == 0, row[1], row[3])
                        while k < end:
                            p = candidate_positions(x_sorted, k, end)
                            count = list_candidate(p[0], k, xm, m, earliest, c, radius2, box, places, x, nbr, count)
                            for u in range(1, wp.static(AHEAD)):
                                if k + u < end:
                                    count = list_candidate(p[u], k + u, xm, m, earliest, c, radius2, box, places, x,
                                                           nbr, count)
                            k += AHEAD
            x_built[m] = xm
        nbr_count[c] = count
        if count > nbr.shape[0]:  # an atomic only for a list that does not fit: one address for all is slow
            wp.atomic_max(longest, 0, count)

    return build_verlet_list


BUILD_VERLET_LIST = {clustered: verlet_list_kernel(clustered) for clustered in (False, True)}


@wp.kernel
def moved_beyond(x: wp.array(dtype=wp.vec3), x_built: wp.array(dtype=wp.vec3), box: PeriodicBox, length: float,
                 member: wp.array(dtype=wp.int32), flag: wp.array(dtype=wp.int32)):
    """flag[g] = 1 when |x_i - x_built_i| (minimum image) > length [m], g the member of i (0 where
    ``member`` is empty; a plain store: all writers store 1)."""
    i = wp.tid()
    if farther_than(x[i], x_built[i], length, box):
        if member.shape[0] > 0:
            flag[member[i]] = 1
        else:
            flag[0] = 1


def read_back(a: wp.array, host: wp.array) -> np.ndarray:
    """The int32 array a on the host (into the pinned ``host``), copied on the current stream and
    waited for on that stream alone (``array.numpy()`` copies on the CUDA default stream, which
    waits for every stream)."""
    wp.copy(host, a, count=a.shape[0])
    if a.device.is_cuda:
        wp.synchronize_stream(wp.get_stream(a.device))
    return host.numpy()[:a.shape[0]].copy()


class NeighbourGrid:
    """The cells of the neighbour search over a box with periodic axes (``radius``: the search
    radius [m]), and the sorts of the particles (``sort_by_cell``) or of their places
    (``sort_places``) into them."""

    def __init__(self, *, lo, hi, periodic, radius: float, count: int, dim: int, device):
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        length = hi - lo
        width = np.empty(3)
        dims = np.empty(3, dtype=int)
        cell = radius / CELLS_PER_RADIUS
        for a in range(3):
            if a >= dim:
                width[a], dims[a] = radius, 1
            elif periodic[a]:
                if length[a] < 2 * radius * (1 - 1e-12):
                    raise ValueError(
                        f"the periodic length along axis {'xyz'[a]} is {length[a]:.6g} m; it must be "
                        f"at least 2 search radii ({2 * radius:.6g} m: support + skin) for minimum-image pairs")
                dims[a] = int(math.floor(length[a] / cell * (1 + 1e-12)))
                width[a] = length[a] / dims[a]
            else:
                width[a] = cell
                dims[a] = int(math.ceil(length[a] / cell)) + 2 * CELLS_PER_RADIUS + 1
        self.radius = float(radius)
        self.dims = tuple(int(d) for d in dims)
        self.cells = Cells()
        self.cells.lo = wp.vec3(*lo)
        self.cells.width = wp.vec3(*width)
        self.cells.inv_width = wp.vec3(*(1.0 / width))
        self.cells.radius = float(radius) * (1 + 1e-5)  # a margin over float32 rounding of the cells' distances
        self.cells.query = float(radius / width[:dim].min())
        self.cells.dims = wp.vec3i(*self.dims)
        active = np.arange(3) < dim
        self.cells.reach = wp.vec3i(*np.where(active, CELLS_PER_RADIUS, 0))
        self.cells.span = wp.vec3i(*np.where(active, np.minimum(2 * CELLS_PER_RADIUS + 1, dims), 1))
        self.count, self.device = count, device
        self._places = None  # the places sorted by cell and their keys, made at the first ``sort_places``
        self._order = None  # a batched ensemble's new order, made at its first sort
        self._none = wp.empty(0, dtype=wp.int32, device=device)
        self._scratch = {}  # element type -> an array of count, for sort_by_cell

    def sort_places(self, x: wp.array, member: wp.array | None = None, groups: int = 1) -> wp.array:
        """The places 0 ... len(x) - 1 sorted by (member, cell of x [m]), each cell's ascending
        (``member``: each particle's of ``groups`` members of a batched ensemble; member 0 without)."""
        n = x.shape[0]
        if self._places is None or self._places.shape[0] < 2 * n:  # the radix sort's scratch: twice the keys
            self._keys = wp.empty(2 * n, dtype=wp.int32, device=self.device)
            self._places = wp.empty(2 * n, dtype=wp.int32, device=self.device)
        wp.launch(place_keys, dim=n, inputs=[x, self._none if member is None else member, self.cells, self._keys,
                                             self._places], device=self.device)
        key_bits = max(1, (groups * math.prod(self.dims) - 1).bit_length())
        wp.utils.radix_sort_pairs(self._keys, self._places, n, end_bit=key_bits)
        return self._places[:n]

    def sort_by_cell(self, arrays, x: wp.array, pid: wp.array, member: wp.array | None = None,
                     rebuild: wp.array | None = None):
        """Reorder every array in ``arrays`` (in place) by (member, cell of x, id): neighbours lie
        close in memory, and the order is a function of the positions x [m] and the ids alone, so
        that a restart sorting by the positions of the last build restores the order of the run
        (and with it the order of every sum over neighbours). With ``member``, each member keeps
        its range of places, reordered where ``rebuild[member]`` is set, as it was elsewhere."""
        n = self.count
        groups = 1 if member is None else rebuild.shape[0]
        keys = wp.empty(2 * n, dtype=wp.int64, device=self.device)
        places = wp.empty(2 * n, dtype=wp.int32, device=self.device)
        wp.launch(sort_keys, dim=n, inputs=[x, pid, self._none if member is None else member, self.cells, keys, places],
                  device=self.device)
        wp.utils.radix_sort_pairs(keys, places, n, end_bit=PID_BITS + (groups * math.prod(self.dims) - 1).bit_length())
        order = places
        if member is not None:
            if self._order is None:
                self._order = wp.empty(n, dtype=wp.int32, device=self.device)
            order = self._order
            wp.launch(keep_members, dim=n, inputs=[places, member, rebuild, order], device=self.device)
        for a in arrays:
            scratch = self._scratch.get(a.dtype)
            if scratch is None:
                scratch = self._scratch[a.dtype] = wp.empty(n, dtype=a.dtype, device=self.device)
            wp.launch(gather, dim=n, inputs=[a, order, scratch], device=self.device)
            wp.launch(assign, dim=n, inputs=[scratch, a], device=self.device)


class BuildTrigger:
    """What a list build redoes (``rebuild``: 1 for each member to rebuild) and the checks that
    ask for one: ``moved`` at once, or ``start_read`` and ``finish_read`` of the flags that the
    drift sets (``flags``, per member: the step's ``Control.moved``) while the rest of the step runs."""

    def __init__(self, box: PeriodicBox, device, members: int):
        self.box, self.device = box, device
        self.flags = wp.zeros(members, dtype=wp.int32, device=device)  # set by ``moved_beyond`` or the drift
        self.rebuild = wp.ones(members, dtype=wp.int32, device=device)
        cuda = wp.get_device(device).is_cuda
        self._flags_host = wp.zeros(members, dtype=wp.int32, device="cpu", pinned=cuda)
        self._read = wp.Event(device) if cuda else None
        self._none = wp.empty(0, dtype=wp.int32, device=device)

    def moved(self, x: wp.array, x_built: wp.array, length: float, count: int,
              member: wp.array | None = None) -> np.ndarray:
        """Per member (one, without ``member``): 1 when one of its particles among the first
        ``count`` is more than ``length`` [m] (minimum image) from its position at the build,
        x_built (one int per member read back to the host, waiting for the device)."""
        wp.launch(moved_beyond, dim=count, inputs=[x, x_built, self.box, length,
                                                   self._none if member is None else member, self.flags],
                  device=self.device)
        self.start_read()
        flags = self.finish_read()
        if flags.any():
            self.flags.zero_()
        return flags

    def start_read(self):
        """Copy the flags to the host behind the work queued so far on the device's stream."""
        wp.copy(self._flags_host, self.flags)
        if self._read is not None:
            wp.get_stream(self.device).record_event(self._read)

    def finish_read(self) -> np.ndarray:
        """The flags as ``start_read`` found them, once the stream has reached that point (work
        queued after it may still run)."""
        if self._read is not None:
            wp.synchronize_event(self._read)
        return self._flags_host.numpy().copy()


class VerletList(BuildTrigger):
    """Neighbours within ``radius`` of every particle, one list per cluster of ``cluster``
    consecutive particles (the union of its members' neighbours; a pass skips j == i). With
    particles sorted into cells the K threads of a cluster share their index and position
    loads; in a 3D box a list of K = 8 (16) holds 2.3 (2.8) times the entries of one particle's
    and takes 0.39 (0.22) of the memory, for 1.7x (2.3x) the time on an H200 (bench/NOTES.md):
    a memory option. A list that does not fit grows to ``LIST_HEADROOM`` times the longest."""

    def __init__(self, grid: NeighbourGrid, box: PeriodicBox, count: int, capacity: int = 32, cluster: int = 1,
                 members: int = 1):
        super().__init__(box, grid.device, members)
        self.grid, self.cluster = grid, int(cluster)
        clusters = -(-count // self.cluster)
        self.count = wp.zeros(clusters, dtype=wp.int32, device=self.device)
        self._longest = wp.zeros(1, dtype=wp.int32, device=self.device)
        self._longest_host = wp.zeros(1, dtype=wp.int32, device="cpu", pinned=wp.get_device(self.device).is_cuda)
        self.nbr = wp.zeros((capacity, clusters), dtype=wp.int32, device=self.device)
        self.start = wp.zeros(members * math.prod(grid.dims) + 1, dtype=wp.int32, device=self.device)
        self._x_sorted = wp.empty(count, dtype=wp.vec4, device=self.device)

    def build(self, x: wp.array, x_built: wp.array, member: wp.array | None = None, in_order: bool = False) -> bool:
        """Rebuild from positions x [m], copied to ``x_built`` (the lists of the members set in
        ``rebuild`` where ``member`` gives each particle's; ``in_order``: the particles were just
        sorted into cell order at x, ``NeighbourGrid.sort_by_cell``); True when the list was
        reallocated (launches that hold it must be recorded again)."""
        member = self._none if member is None else member
        places = self._none if in_order else self.grid.sort_places(x, member, self.rebuild.shape[0])
        wp.launch(cell_starts, dim=x.shape[0] + 1, inputs=[x, places, member, self.grid.cells, self.start],
                  device=self.device)
        wp.launch(sorted_positions, dim=x.shape[0], inputs=[x, places, self._x_sorted], device=self.device)
        grown = False
        while True:
            self._longest.zero_()
            wp.launch(BUILD_VERLET_LIST[self.cluster > 1], dim=self.count.shape[0], device=self.device,
                      inputs=[self.start, places, self._x_sorted, self.grid.cells, x, self.box, self.grid.radius,
                              self.cluster, member, self.rebuild, self.nbr, self.count, x_built, self._longest])
            longest = int(read_back(self._longest, self._longest_host)[0])  # 0 where every list fits
            if longest <= self.nbr.shape[0]:
                return grown
            rows = int(longest * LIST_HEADROOM) + 1
            nbr = wp.zeros((rows, self.count.shape[0]), dtype=wp.int32, device=self.device)
            wp.copy(nbr[:self.nbr.shape[0]], self.nbr)  # the lists of members not rebuilt stay
            self.nbr, grown = nbr, True

    def struct(self) -> NeighbourList:
        """The passes' view of this list."""
        nl = NeighbourList()
        nl.nbr, nl.count, nl.cluster = self.nbr, self.count, self.cluster
        return nl


class CellList(BuildTrigger):
    """The list-free search: the particles sorted by (member, cell) at each build (``sort_by_cell``)
    and the first place of each cell, ``start``; a pass visits the particles of the cells that
    come within the search radius of a particle's position at the build, a range of places per
    row of cells (kernels.passes.row_of_cells), and keeps those within the support. No list in
    memory (a cell of half the search radius holds about 4.5 particles in 3D: one int32 per
    cell); the candidates are about 3.4 times the neighbours in 3D, against a list's 1.3."""

    def __init__(self, grid: NeighbourGrid, box: PeriodicBox, count: int, members: int = 1):
        super().__init__(box, grid.device, members)
        self.grid = grid
        self.start = wp.zeros(members * math.prod(grid.dims) + 1, dtype=wp.int32, device=self.device)
        self._member = self._none

    def build(self, x: wp.array, x_built: wp.array, member: wp.array | None = None, in_order: bool = True) -> bool:
        """After the sort by cell of x [m] (``NeighbourGrid.sort_by_cell``: ``in_order``, always):
        x_built = x for the members set in ``rebuild`` (where ``member`` gives each particle's),
        and the cells' first places at x_built; False (nothing is reallocated)."""
        self._member = self._none if member is None else member
        wp.launch(keep_built, dim=x.shape[0], inputs=[x, self._member, self.rebuild, x_built], device=self.device)
        wp.launch(cell_starts, dim=x.shape[0] + 1, device=self.device,
                  inputs=[x_built, self._none, self._member, self.grid.cells, self.start])
        return False

    def struct(self) -> NeighbourCells:
        """The passes' view of these cells."""
        nl = NeighbourCells()
        nl.start, nl.member, nl.cells = self.start, self._member, self.grid.cells
        return nl


def make_box(lo, hi, periodic) -> PeriodicBox:
    """A ``PeriodicBox`` struct for the kernels."""
    box = PeriodicBox()
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    period = np.where(periodic, hi - lo, 0.0)
    box.lo = wp.vec3(*lo)
    box.hi = wp.vec3(*hi)
    box.period = wp.vec3(*period)
    box.inv_period = wp.vec3(*np.where(period > 0, 1.0 / np.where(period > 0, period, 1.0), 0.0))
    return box
