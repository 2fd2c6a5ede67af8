"""The two shapes of kernel every SPH pass takes: a loop over each particle's neighbours, and an
update of each particle by itself. Both are factories: a pass is made of small ``@wp.func`` hooks
(what to accumulate over the neighbours, what to write), and the factory compiles them into one
kernel with ``wp.static``, so that a pass is one fused loop and a hook that is not there costs
nothing.

Every kernel takes the same four structs: where the neighbours are (``NeighbourList`` or
``NeighbourCells``), the particle arrays (``particles``), the model's constants (``constants``) and
the step's ``control``; their struct types are made per model (``structure``), so the hooks are generic
(``typing.Any``) and read the fields they need by name (``particles.rho[j]``, ``constants.viscosity.mu``), a
neighbour's x, n, v and P from its record (``neighbour_v(particles, j)``, ``NeighbourRecord``).
"""

from dataclasses import dataclass
from functools import cache
from typing import Any

import warp as wp

from warpsph.kernels.arithmetic import root
from warpsph.kernels.geometry import Cells, cell_index, minimum_image, wrap_cell

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.struct
class NeighbourList:
    """Verlet list: ``nbr[k, c]`` is the k-th of ``count[c]`` neighbours of cluster c, the
    particles c K ... c K + K - 1 (K = ``cluster``); column-major, so that the threads of a warp
    read their k-th neighbours from one cache line."""

    nbr: wp.array2d(dtype=wp.int32)
    count: wp.array(dtype=wp.int32)
    cluster: int


@wp.struct
class NeighbourCells:
    """The list-free search: the particles sorted by (member, cell) at the last build, and
    ``start[g C + c]`` the first place of member g's cell c (C cells; ``member`` empty: one member)."""

    start: wp.array(dtype=wp.int32)
    member: wp.array(dtype=wp.int32)
    cells: Cells


@wp.struct
class NeighbourRecord:
    """What a pass reads of a neighbour j, in one 32-byte record per particle: the state's x, n, v
    and P are strided views into an array of these (warpsph.state), so that a pass reads them at
    one address in two 16-byte loads (``neighbour_x``, ``neighbour_n``, ``neighbour_v``,
    ``neighbour_p``), where four arrays took four addresses and eight loads."""

    x: wp.vec3  # position [m]
    n: float  # number density [1/m^d]
    v: wp.vec3  # velocity [m/s]
    p: float  # pressure [Pa in 3D, N/m in 2D]


# half of record j (first float: 0 or 4) as a vec4: on a GPU one 16-byte load (a record is 32 bytes
# and Warp's arrays start 256-byte aligned), where reading the fields took four 4-byte loads, each
# spread by a warp over up to eight times the cache sectors of a field's own array
_RECORD_HALF = """
const float* f = reinterpret_cast<const float*>(&near.data[j]) + {first};
#if defined(__CUDA_ARCH__)
const float4 q = *reinterpret_cast<const float4*>(f);
return wp::vec4(q.x, q.y, q.z, q.w);
#else
return wp::vec4(f[0], f[1], f[2], f[3]);
#endif
"""


assert [getattr(NeighbourRecord.ctype, f).offset for f in ("x", "n", "v", "p")] == [0, 12, 16, 28]  # the halves' layout


@wp.func_native(_RECORD_HALF.format(first=0))
def position_and_density(near: wp.array(dtype=NeighbourRecord), j: int) -> wp.vec4:
    """(x, n) of record j in one load."""


@wp.func_native(_RECORD_HALF.format(first=4))
def velocity_and_pressure(near: wp.array(dtype=NeighbourRecord), j: int) -> wp.vec4:
    """(v, P) of record j in one load."""


# half of record i set to q, on a GPU in one 16-byte store, where a field's 4-byte stores each spread
# a warp over 32 sectors (the per-particle kernels were bound by the L2: bench/NOTES.md, f5e5f70)
_STORE_RECORD_HALF = """
float* f = reinterpret_cast<float*>(&near.data[i]) + {first};
#if defined(__CUDA_ARCH__)
*reinterpret_cast<float4*>(f) = make_float4(q[0], q[1], q[2], q[3]);
#else
f[0] = q[0]; f[1] = q[1]; f[2] = q[2]; f[3] = q[3];
#endif
"""


@wp.func_native(_STORE_RECORD_HALF.format(first=0))
def store_position_and_density(near: wp.array(dtype=NeighbourRecord), i: int, q: wp.vec4):
    """(x, n) of record i set to q in one store."""


@wp.func_native(_STORE_RECORD_HALF.format(first=4))
def store_velocity_and_pressure(near: wp.array(dtype=NeighbourRecord), i: int, q: wp.vec4):
    """(v, P) of record i set to q in one store."""


@wp.func_native("""
#if defined(__CUDA_ARCH__)
const float4 q = *reinterpret_cast<const float4*>(&a.data[k]);  // Warp's arrays start 256-byte aligned
return wp::vec4(q.x, q.y, q.z, q.w);
#else
return a.data[k];
#endif
""")
def load_vec4(a: wp.array(dtype=wp.vec4), k: int) -> wp.vec4:
    """a[k] in one 16-byte load on a GPU (Warp's vec4 is 4-byte aligned: four loads otherwise)."""


@wp.func
def neighbour_x(particles: Any, j: int) -> wp.vec3:
    """Neighbour j's position [m]."""
    q = position_and_density(particles.near, j)
    return wp.vec3(q[0], q[1], q[2])


@wp.func
def neighbour_n(particles: Any, j: int) -> float:
    """Neighbour j's number density [1/m^d]."""
    return position_and_density(particles.near, j)[3]


@wp.func
def neighbour_v(particles: Any, j: int) -> wp.vec3:
    """Neighbour j's velocity [m/s]."""
    q = velocity_and_pressure(particles.near, j)
    return wp.vec3(q[0], q[1], q[2])


@wp.func
def neighbour_p(particles: Any, j: int) -> float:
    """Neighbour j's pressure."""
    return velocity_and_pressure(particles.near, j)[3]


@dataclass(frozen=True)
class PassTypes:
    """The struct types every kernel of a model takes: particle arrays, constants, control."""

    Particles: Any
    Constants: Any
    Control: Any


def structure(name: str, fields: dict):
    """A ``wp.struct`` type called ``name`` with ``fields`` (name -> Warp type), made at run time."""
    cls = type(name, (), {"__annotations__": dict(fields), "__module__": __name__, "__qualname__": name})
    return wp.struct(cls)


SEARCHES = {"lists": NeighbourList, "cells": NeighbourCells}  # search -> the struct a pass takes


@cache
def pass_result(dtype):
    """The struct that carries a neighbour pass's result array (``values``, element ``dtype``). In a
    struct, not an argument of its own: Warp compiles a second CPU entry of a kernel whose array
    arguments are all 1D (its contiguous-stride specialisation), a fifth of a model's CPU build."""
    return structure(f"PassResult_{wp.types.type_repr(dtype).replace('.', '_')}", {"values": wp.array(dtype=dtype)})


def result_of(values: wp.array):
    """The pass result struct holding the array ``values``."""
    result = pass_result(values.dtype)()
    result.values = values
    return result


@wp.func
def search_start(q: wp.vec3, g: Cells) -> wp.vec3i:
    """The first cell (unwrapped) of a search around position q (in cell units) along each axis:
    reach cells below q's own, or, along an axis of fewer cells than a search spans, the cell of
    q less the query radius (``g.query``), where a HashGrid query starts its single pass over them."""
    low = wp.vec3i(0)
    for a in range(3):
        if g.span[a] < 2 * g.reach[a] + 1:
            low[a] = int(wp.floor(q[a] - g.query))
        else:
            low[a] = int(wp.floor(q[a])) - g.reach[a]
    return low


@wp.func
def row_of_cells(start: wp.array(dtype=wp.int32), first: int, q: wp.vec3, low: wp.vec3i, dy: int, dz: int,
                 g: Cells) -> wp.vec4i:
    """The places of the candidates in one row (along x) of the cells around position q (in cell
    units): the row at offsets dy, dz from q's cell, over the cells that come within the search
    radius of q, as two ranges of places (j0, n0 places from j0; j1, n1 from j1: the row wraps at
    most once); no places where the row lies beyond the radius. ``first``: the member's first
    cell; ``low``: the search's first cells, ``search_start(q, g)``."""
    cy = low[1] + dy
    cz = low[2] + dz
    gap_y = wp.max(0.0, wp.max(float(cy) - q[1], q[1] - float(cy + 1))) * g.width[1]
    gap_z = wp.max(0.0, wp.max(float(cz) - q[2], q[2] - float(cz + 1))) * g.width[2]
    # an axis of fewer cells than a search spans holds each cell once, at its nearer image or not:
    # no gap along it, and the whole row along x
    gap_y = wp.where(g.span[1] < 2 * g.reach[1] + 1, 0.0, gap_y)
    gap_z = wp.where(g.span[2] < 2 * g.reach[2] + 1, 0.0, gap_z)
    free2 = g.radius * g.radius - gap_y * gap_y - gap_z * gap_z
    if free2 <= 0.0:
        return wp.vec4i(0, 0, 0, 0)
    half = wp.sqrt(free2) * g.inv_width[0]  # the radius left along x, in cells
    x_lo = low[0]
    x_hi = x_lo + g.span[0] - 1
    if g.span[0] == 2 * g.reach[0] + 1:
        x_lo = wp.max(int(wp.floor(q[0] - half)), x_lo)
        x_hi = wp.min(int(wp.floor(q[0] + half)), x_hi)
    row = first + cell_index(wp.vec3i(0, wrap_cell(cy, g.dims[1]), wrap_cell(cz, g.dims[2])), g)
    a0 = wrap_cell(x_lo, g.dims[0])
    b0 = wp.min(a0 + x_hi - x_lo + 1, g.dims[0])
    b1 = a0 + x_hi - x_lo + 1 - b0
    j0 = start[row + a0]
    j1 = start[row]
    return wp.vec4i(j0, start[row + b0] - j0, j1, start[row + b1] - j1)


def neighbour_pass(*, module: str, name: str, types, select, begin, pair, finish, out_dtype=float,
                   max_registers=None, search: str = "lists", index_ahead: bool = False):
    """A kernel over particles i (those ``select(i, particles, constants)`` accepts) that visits i's neighbours:

        sums = begin(i, particles, constants, control)
        for each neighbour j != i with r_ij = |x_i - x_j| (minimum image) < constants.kernel.support:
            sums = pair(sums, i, j, r_ij, r, particles, constants, control)
        finish(sums, i, particles, constants, control, out)

    A particle struct with a ``near`` record array (``NeighbourRecord``) gives the candidates' positions from it.
    ``search``: the candidates j are i's Verlet list ("lists"), or the particles of the cells that
    come within the search radius of i's position at the last build ("cells": no list in memory;
    a range of places per row of cells, ``row_of_cells``), visited in the order of the list's
    query and so summed in the same order: the same numbers bit for bit. ``types`` (PassTypes)
    holds the struct types of the model; ``out`` carries the pass's own result array (diagnostics),
    ``out.values``, element type ``out_dtype`` (``pass_result``). ``index_ahead`` (lists): the next entry's index is loaded before
    the present entry's pair work, so that its load, from a list that streams from memory, waits
    for no pair; a pass whose pair work bounds it by instruction issue (the pair noise's Philox)
    only pays for the load's few instructions (bench/NOTES.md)."""
    Particles, Constants, Control = types.Particles, types.Constants, types.Control
    if search not in SEARCHES:
        raise ValueError(f"neighbour search {search!r}: must be one of {tuple(SEARCHES)}")
    Neighbours = SEARCHES[search]
    packed = "near" in Particles.vars  # j's position from its record (NeighbourRecord)

    @wp.func(module=module, name=f"{name}_position")
    def position(particles: Particles, j: int) -> wp.vec3:
        if wp.static(packed):
            return neighbour_x(particles, j)
        return particles.x[j]

    @wp.kernel(module=module, name=name, enable_backward=False, cuda_max_registers=max_registers)
    def kernel(nl: Neighbours, particles: Particles, constants: Constants, control: Control,
               out: pass_result(out_dtype)):
        i = wp.tid()
        if wp.static(select)(i, particles, constants):
            sums = wp.static(begin)(i, particles, constants, control)
            xi = particles.x[i]
            if wp.static(search == "lists"):
                cl = i // nl.cluster
                entries = nl.count[cl]
                if wp.static(index_ahead):
                    j_ahead = nl.nbr[0, cl]
                for k in range(entries):
                    if wp.static(index_ahead):
                        j = j_ahead & 0x7FFFFFFF  # j >= 0: the mask spares the negative-index wrap of j's loads
                        if k + 1 < entries:
                            j_ahead = nl.nbr[k + 1, cl]
                    else:
                        j = nl.nbr[k, cl] & 0x7FFFFFFF
                    if j == i:  # a cluster's list holds its own members
                        continue
                    r_ij = minimum_image(xi - position(particles, j), constants.box)
                    r = root(wp.dot(r_ij, r_ij))
                    if r >= constants.kernel.support:
                        continue
                    sums = wp.static(pair)(sums, i, j, r_ij, r, particles, constants, control)
            else:
                g = nl.cells
                q = wp.cw_mul(particles.x_built[i] - g.lo, g.inv_width)  # i's place at the build, in cells
                low = search_start(q, g)
                first = int(0)  # the member's first cell
                if nl.member.shape[0] > 0:
                    first = nl.member[i] * g.dims[0] * g.dims[1] * g.dims[2]
                for dz in range(g.span[2]):
                    for dy in range(g.span[1]):
                        places = row_of_cells(nl.start, first, q, low, dy, dz, g)
                        for part in range(2):  # the row's two ranges of places (it wraps at most once)
                            j0 = wp.where(part == 0, places[0], places[2])
                            # the candidate test of the lists' loop, written out again: a @wp.func for
                            # both keeps the kernel's constants out of registers (density pass: 70 -> 85
                            # PTX per entry)
                            for place in range(j0, j0 + wp.where(part == 0, places[1], places[3])):
                                j = place & 0x7FFFFFFF  # as the list's j: the mask spares the negative-index wrap
                                if j == i:
                                    continue
                                r_ij = minimum_image(xi - position(particles, j), constants.box)
                                r = root(wp.dot(r_ij, r_ij))
                                if r >= constants.kernel.support:
                                    continue
                                sums = wp.static(pair)(sums, i, j, r_ij, r, particles, constants, control)
            wp.static(finish)(sums, i, particles, constants, control, out)

    return kernel


def particle_pass(*, module: str, name: str, types, update):
    """A kernel that calls ``update(i, particles, constants, control)`` for every particle i of the launch."""
    Particles, Constants, Control = types.Particles, types.Constants, types.Control

    @wp.kernel(module=module, name=name, enable_backward=False)
    def kernel(particles: Particles, constants: Constants, control: Control):
        wp.static(update)(wp.tid(), particles, constants, control)

    return kernel


def sequence(updates, *, module: str, name: str):
    """One ``@wp.func`` update(i, particles, constants, control) that applies ``updates`` to particle i in turn: the
    per-particle stages that follow one another in a step, as one kernel (``particle_pass``), read
    and write each particle's fields once, where a kernel each read them again. Each link names the
    next by ``wp.static``, as ``chain``'s do."""
    head = updates[0]
    if len(updates) == 1:
        return head
    tail = sequence(updates[1:], module=module, name=name + "_")

    @wp.func(module=module, name=name)
    def both(i: int, particles: Any, constants: Any, control: Any):
        wp.static(head)(i, particles, constants, control)
        wp.static(tail)(i, particles, constants, control)

    return both


def chain(funcs, *, module: str, name: str):
    """One ``@wp.func`` f(x, a, b, c, d) that applies ``funcs`` in turn, x = g(x, a, b, c, d), and
    returns x: the hooks of the terms, in order, as one function. Each link names the next by a
    ``wp.static`` resolved where it is declared, so that Warp's module hash covers every hook
    (a ``wp.static`` that indexes a list by a loop variable is resolved only at code generation,
    and Warp leaves it out of the hash of a generic function)."""
    if not funcs:
        @wp.func(module=module, name=name)
        def nothing(x: Any, a: Any, b: Any, c: Any, d: Any):
            return x

        return nothing
    head, tail = funcs[0], chain(funcs[1:], module=module, name=name + "_")

    @wp.func(module=module, name=name)
    def link(x: Any, a: Any, b: Any, c: Any, d: Any):
        return wp.static(tail)(wp.static(head)(x, a, b, c, d), a, b, c, d)

    return link


@wp.func
def fluid_particles(i: int, particles: Any, constants: Any) -> bool:
    """``select`` of the passes over fluid particles."""
    return constants.phase_solid[particles.phase[i]] == 0


@wp.func
def solid_particles(i: int, particles: Any, constants: Any) -> bool:
    """``select`` of the passes over solid particles."""
    return constants.phase_solid[particles.phase[i]] != 0
