"""The transport-velocity formulation (Adami, Hu and Adams 2013, JCP 241, 292): fluid particles
drift with the transport velocity v~ = v + du, du = (dt/2) a_b, instead of v, where a_b = -(p_b /
m_i) sum_j (V_i^2 + V_j^2) grad W_ij (V = 1/n) is the acceleration a uniform background pressure
p_b would give. It vanishes on a uniform particle distribution and pushes a disordered one back
toward uniformity, next to walls too (solid neighbours count with V_j = V_i), so that particles
keep the lattice-like order the operators are accurate on. With ``stress`` the momentum equation
takes the extra stress of drifting at v + du, (1/rho) div(rho v (x) du) (warpsph.terms.shifted_drift,
which particle shifting shares); without it, as in creeping flow, it is left out (it is of order
v du).

Next to walls du is what the filled wall makes it (the wall counts as fluid at rest). Every
fluid neighbour counts, of either phase, so du would not stop at a fluid-fluid interface (the term
refuses two fluids), and at a free surface a_b pushes the particles out of the fluid: the term is
for confined flows of one fluid (particle shifting has an interface and a free-surface treatment). The shift is not part
of a Hamiltonian dynamics, so the term refuses the random stress (kT > 0)."""

from dataclasses import dataclass
from typing import Any
import math

import warp as wp

from warpsph.params import ParameterError
from warpsph.terms.base import At, Field, Hooks, Stage, Term, register
from warpsph.terms.shifted_drift import SHIFT_SUMS, SHIFT_VELOCITY, shift_begin, shift_stress, shifted_drift


@wp.struct
class TransportConstants:
    p_background: float  # background pressure p_b [Pa in 3D, N/m in 2D]


@wp.func
def background_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    sums.background += (sums.inv_ni * sums.inv_ni + pair.inv_nj * pair.inv_nj) * pair.grad_w
    return sums


@wp.func
def background_and_stress_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    return shift_stress(background_pair(sums, pair, particles, constants, control), pair, particles, constants, control)


@wp.func
def background_finish(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    # a_b = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad W_ij
    particles.transport_acc[i] = -(constants.transport_velocity.p_background * sums.inv_mi) * sums.background
    return sums


@wp.func
def transport_drift(i: int, particles: Any, constants: Any, control: Any):
    shifted_drift(i, particles, constants, control, 0.5 * control.dt[0] * particles.transport_acc[i])


@register
@dataclass(frozen=True)
class TransportVelocity(Term):
    """Particles drift with the transport velocity of a background pressure ``p_background``."""

    name = "transport_velocity"
    conflicts = {"pairwise": "the transport velocity does not stop at a fluid-fluid interface (it would carry "
                             "particles across): with two fluids use particle shifting (parameter 'shifting')",
                 "random_stress": "the transport velocity shifts particles outside the Hamiltonian dynamics that the "
                                  "random stress keeps at kB T: it cannot run with kT > 0"}
    fields = (Field("transport_acc", wp.vec3, "m s-2", "the background pressure's acceleration a_b of the last "
                    "force pass"), SHIFT_VELOCITY)
    Constants = TransportConstants

    p_background: float = 0.0  # background pressure p_b [Pa in 3D, N/m in 2D]
    stress: bool = False  # the momentum equation takes the extra stress rho v (x) (v~ - v)

    def key(self, model) -> tuple:
        return (self.stress,)

    def check(self, model):
        if not (math.isfinite(self.p_background) and self.p_background > 0):
            raise ParameterError(f"parameter 'p_background' = {self.p_background!r} is not allowed: must be > 0")

    def constants(self, model, device):
        k = TransportConstants()
        k.p_background = self.p_background
        return k

    def hooks(self, model) -> Hooks:
        if self.stress:
            return Hooks(sums={"background": wp.vec3, **SHIFT_SUMS}, begin=shift_begin,
                         pair=background_and_stress_pair, finish=background_finish)
        return Hooks(sums={"background": wp.vec3}, pair=background_pair, finish=background_finish)

    def stages(self, model) -> tuple:
        return (Stage(At.DRIFT, "drift", "particles", (transport_drift,)),)
