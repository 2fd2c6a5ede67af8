"""Number density up to a free surface: the continuity equation (seed: dn_i/dt = sum_j (v_i - v_j)
. grad W_ij; warpsph.terms.continuity's pair sum and Euler step) from the lattice's n0.

A summation misses the kernel's outer part at a free surface and halves n there, so every fluid
particle starts at n0 (at the forces of t = 0, the step counter at -1), and a list build sums n
afresh only where the kernel is full (the sum at least FULL n0): the surface's particles keep the
continuity equation's n, the interior's cannot drift from their arrangement. The start is an
AFTER_DENSITY stage, the one step point that follows the engine's summation at t = 0: a launch in
every step that acts only at step -1."""

from dataclasses import dataclass
from functools import cache
from typing import Any

import math

import warp as wp

from warpsph.kernels.passes import fluid_particles
from warpsph.kernels.smoothing import kernel_value
from warpsph.terms.base import At, Hooks, Stage, Term, register
from warpsph.terms.continuity import Continuity, continuity_euler, continuity_finish, continuity_pair

FULL = 0.97  # n / n0 of a kernel sum above which a particle's kernel is filled (as shifting's SURFACE_COMPLETENESS)


@wp.struct
class FreeContinuityConstants:
    n0: float  # the calibration's lattice number density [1/m^d]
    n_full: float  # FULL n0 [1/m^d]


@cache
def start_at_n0(state_of_n):
    """The AFTER_DENSITY update: n = n0, rho and P from it, of a fluid particle at the forces of t = 0."""

    @wp.func(name=f"free_continuity_start_{state_of_n.key}")
    def start(i: int, particles: Any, constants: Any, control: Any):
        if control.step[0] < 0 and constants.phase_solid[particles.phase[i]] == 0:
            particles.n[i] = constants.free_continuity.n0
            wp.static(state_of_n)(i, particles, constants)

    return start


@wp.func
def interior_begin(i: int, particles: Any, constants: Any, control: Any):
    return kernel_value(0.0, constants.kernel)  # self


@wp.func
def interior_pair(sums: float, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
    return sums + kernel_value(r, constants.kernel)


@wp.func
def interior_finish(sums: float, i: int, particles: Any, constants: Any, control: Any, out: Any):
    # seed, SPH discretization: n_i = sum_j W(r_i - r_j), where i's kernel is full
    if sums >= constants.free_continuity.n_full:
        particles.n[i] = sums


@register
@dataclass(frozen=True)
class FreeContinuity(Term):
    """n_i from dn_i/dt, starting at n0 and summed afresh only where the kernel is full."""

    name = "free_continuity"
    fields = Continuity.fields
    conflicts = {"continuity": "each integrates n; a free surface takes free_continuity alone"}
    Constants = FreeContinuityConstants

    def constants(self, model, device):
        k = FreeContinuityConstants()
        k.n0, k.n_full = math.nan, math.inf  # until the calibration
        return k

    def calibrate(self, k: FreeContinuityConstants, model, values: dict):
        k.n0, k.n_full = values["n0"], FULL * values["n0"]

    def hooks(self, model) -> Hooks:
        return Hooks(sums={"dn": float}, pair=continuity_pair, finish=continuity_finish)

    def stages(self, model) -> tuple:
        density = ("n", "rho", "p")
        return (Stage(At.DENSITY, "euler", "particles", (continuity_euler,)),
                Stage(At.DENSITY, "state", "core", ("state_from_n",), halo=density),
                Stage(At.AFTER_DENSITY, "start", "particles", (start_at_n0(model.equation_of_state()),),
                      halo=density),
                Stage(At.BUILD, "interior", "neighbours", (fluid_particles, interior_begin, interior_pair,
                                                          interior_finish)),
                Stage(At.BUILD, "state", "core", ("state_from_n",), halo=density))
