"""The two shapes of kernel every SPH pass takes: a loop over each particle's neighbours, and an
update of each particle by itself. Both are factories: a pass is made of small ``@wp.func`` hooks
(what to accumulate over the neighbours, what to write), and the factory compiles them into one
kernel with ``wp.static``, so that a pass is one fused loop and a hook that is not there costs
nothing.

Every kernel takes the same four structs: the Verlet list (``NeighbourList``), the particle arrays
(``s``), the model's constants (``m``) and the step's control (``c``); their struct types are made
per model (``structure``), so the hooks are generic (``typing.Any``) and read the fields they need
by name (``s.v[j]``, ``m.viscosity.mu``).
"""

from dataclasses import dataclass
from typing import Any

import warp as wp

from warpsph.kernels.geometry import minimum_image

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.struct
class NeighbourList:
    """Verlet list: ``nbr[k, c]`` is the k-th of ``count[c]`` neighbours of cluster c, the
    particles c K ... c K + K - 1 (K = ``cluster``); column-major, so that the threads of a warp
    read their k-th neighbours from one cache line."""

    nbr: wp.array2d(dtype=wp.int32)
    count: wp.array(dtype=wp.int32)
    cluster: int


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


def neighbour_pass(*, module: str, name: str, types, select, begin, pair, finish, out_dtype=float,
                   max_registers=None):
    """A kernel over particles i (those ``select(i, s, m)`` accepts) that walks i's Verlet list:

        o = begin(i, s, m, c)
        for each neighbour j != i with r_ij = |x_i - x_j| (minimum image) < m.kernel.support:
            o = pair(o, i, j, r_ij, r, s, m, c)
        finish(o, i, s, m, c, out)

    ``types`` (PassTypes) holds the struct types of the model; ``out`` is the pass's own result
    array (diagnostics), element type ``out_dtype``."""
    Particles, Constants, Control = types.Particles, types.Constants, types.Control

    @wp.kernel(module=module, name=name, enable_backward=False, cuda_max_registers=max_registers)
    def kernel(nl: NeighbourList, s: Particles, m: Constants, c: Control, out: wp.array(dtype=out_dtype)):
        i = wp.tid()
        if wp.static(select)(i, s, m):
            o = wp.static(begin)(i, s, m, c)
            xi = s.x[i]
            cl = i // nl.cluster
            for k in range(nl.count[cl]):
                j = nl.nbr[k, cl] & 0x7FFFFFFF  # j >= 0: the mask spares the negative-index wrap of j's loads
                if j == i:  # a cluster's list holds its own members
                    continue
                r_ij = minimum_image(xi - s.x[j], m.box)
                r = wp.length(r_ij)
                if r >= m.kernel.support:
                    continue
                o = wp.static(pair)(o, i, j, r_ij, r, s, m, c)
            wp.static(finish)(o, i, s, m, c, out)

    return kernel


def particle_pass(*, module: str, name: str, types, update):
    """A kernel that calls ``update(i, s, m, c)`` for every particle i of the launch."""
    Particles, Constants, Control = types.Particles, types.Constants, types.Control

    @wp.kernel(module=module, name=name, enable_backward=False)
    def kernel(s: Particles, m: Constants, c: Control):
        wp.static(update)(wp.tid(), s, m, c)

    return kernel


def array_pass(*, module: str, name: str, types, update):
    """A kernel that calls ``update(y, rate, i, s, m, c)`` for every particle i: an update of the
    float array y by the float array rate (the explicit Euler steps of C and n)."""
    Particles, Constants, Control = types.Particles, types.Constants, types.Control

    @wp.kernel(module=module, name=name, enable_backward=False)
    def kernel(y: wp.array(dtype=float), rate: wp.array(dtype=float), s: Particles, m: Constants, c: Control):
        wp.static(update)(y, rate, wp.tid(), s, m, c)

    return kernel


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
def fluid_particles(i: int, s: Any, m: Any) -> bool:
    """``select`` of the passes over fluid particles."""
    return m.phase_solid[s.phase[i]] == 0


@wp.func
def solid_particles(i: int, s: Any, m: Any) -> bool:
    """``select`` of the passes over solid particles."""
    return m.phase_solid[s.phase[i]] != 0
