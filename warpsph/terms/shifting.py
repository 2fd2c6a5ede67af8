"""Particle shifting (Lind, Xu, Stansby and Rogers 2012, JCP 231, 1499; the delta+-SPH form of
Sun, Colagrossi, Marrone and Zhang 2017, CPC 215, 102): fluid particles drift at v + du with

    du_i = -A h v_max sum_j [1 + R (W_ij / W(dx))^4] grad W_ij V_j,

the descent of the particle concentration's gradient with Monaghan's anti-clumping factor (R = 0.2),
so a particle moves per step by A h v_max dt |grad C| (Lind et al. take A from 1 to 6; Sun et
al.'s CFL Ma (2h)^2 is such a coefficient). |du| is capped at v_max / 2. The
momentum equation takes the extra stress of the shift, (1/rho) div(rho v (x) du), as the
transport velocity does (warpsph.terms.shifted_drift).

Every neighbour counts, fluid of either phase and solid (a filled wall looks like fluid at rest,
so a particle next to a wall shifts only to even out its spacing). Two kinds of surface keep only
the tangential part of du (Lind et al. 2012, section 3.2): within r_c of a fluid-fluid interface
(where i has neighbours of another phase; the normal is their colour gradient), so that particles
do not cross it, and within about r_c of a free surface (where i's kernel is not filled, sum_j
W_ij V_j + W(0) / n_i < 0.97; the normal is the gradient of that sum), so that particles are not
pushed out of the fluid; a scene without one (``free_surface = False``: the periodic boxes filled
with fluid) compiles that test out. The shift is not part of a Hamiltonian dynamics, so the term
refuses the random stress (kT > 0)."""

from dataclasses import dataclass
from functools import cache
from typing import Any
import math

import warp as wp

from warpsph.kernels.fluid import shifting_weight
from warpsph.kernels.smoothing import get_kernel
from warpsph.params import ParameterError
from warpsph.terms.base import At, Field, Hooks, Stage, Term, register
from warpsph.terms.shifted_drift import SHIFT_SUMS, SHIFT_VELOCITY, shift_begin, shift_stress, shifted_drift

SURFACE_COMPLETENESS = 0.97  # below this kernel sum a particle is within about r_c of a free surface
SHIFT_CAP = 0.5  # |du| <= SHIFT_CAP v_max (the Verlet list allows particles up to 1.5 v_max)


@wp.struct
class ShiftingConstants:
    diffusivity: float  # A h v_max [m^2/s]
    inv_w_dx: float  # 1 / W(dx) [m^d]
    w0: float  # W(0) [1/m^d]
    du_max: float  # cap on |du| [m/s]


@wp.func
def without_normal(du: wp.vec3, normal: wp.vec3) -> wp.vec3:
    """du less its component along ``normal`` (unchanged where normal is zero)."""
    length = wp.length(normal)
    if length > 0.0:
        n = normal / length
        return du - wp.dot(du, n) * n
    return du


@cache
def shifting_pair(interfaces: bool, free_surface: bool):
    """The pair hook: the concentration gradient, with ``free_surface`` the kernel sum and the
    surface normal, and with ``interfaces`` (more than one fluid phase) the normal of a fluid-fluid
    interface."""

    @wp.func(name=f"shifting_pair_{int(interfaces)}{int(free_surface)}")
    def pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
        if wp.static(free_surface):
            sums.completeness += pair.w * pair.inv_nj
            sums.surface_normal -= pair.inv_nj * pair.grad_w
        weight = shifting_weight(pair.w, constants.shifting.inv_w_dx)
        sums.concentration_gradient += (weight * pair.inv_nj) * pair.grad_w
        if wp.static(interfaces):
            if not pair.solid and particles.phase[pair.j] != sums.phase_i:
                sums.interface_normal -= pair.inv_nj * pair.grad_w
        return shift_stress(sums, pair, particles, constants, control)

    return pair


@cache
def shifting_finish(free_surface: bool):
    """The finish hook: du from the concentration gradient, tangential near an interface and, with
    ``free_surface``, near a free surface; capped."""

    @wp.func(name=f"shifting_finish_{int(free_surface)}")
    def finish(sums: Any, i: int, particles: Any, constants: Any, control: Any):
        # du_i = -A h v_max sum_j [1 + R (W_ij / W(dx))^4] grad W_ij V_j; tangential near a surface or an interface; capped
        du = -constants.shifting.diffusivity * sums.concentration_gradient
        du = without_normal(du, sums.interface_normal)
        if wp.static(free_surface):
            if sums.completeness + constants.shifting.w0 * sums.inv_ni < wp.static(SURFACE_COMPLETENESS):
                du = without_normal(du, sums.surface_normal)
        speed = wp.length(du)
        if speed > constants.shifting.du_max:
            du = du * (constants.shifting.du_max / speed)
        particles.shift[i] = du
        return sums

    return finish


@wp.func
def shifting_drift(i: int, particles: Any, constants: Any, control: Any):
    shifted_drift(i, particles, constants, control, particles.shift[i])


@register
@dataclass(frozen=True)
class Shifting(Term):
    """Particles drift at v + du, du down the gradient of their concentration (``coefficient`` A)."""

    name = "shifting"
    conflicts = {"transport_velocity": "particle shifting and the transport velocity each set the particles' "
                                       "drift: switch one off (parameter 'shifting' = 0, or 'transport' = 0)",
                 "random_stress": "particle shifting moves particles outside the Hamiltonian dynamics that the "
                                  "random stress keeps at kB T: it cannot run with kT > 0"}
    fields = (Field("shift", wp.vec3, "m s-1", "the shifting velocity du of the last force pass"), SHIFT_VELOCITY)
    Constants = ShiftingConstants

    coefficient: float = 2.0  # A: du = -A h v_max grad C
    free_surface: bool = True  # the scene may have a free surface (False: a periodic box filled with fluid)

    def check(self, model):
        if not (math.isfinite(self.coefficient) and 0 < self.coefficient <= 10):
            raise ParameterError(f"parameter 'shifting' (coefficient A) = {self.coefficient!r} is not allowed: "
                                 "must be in (0, 10]")

    def constants(self, model, device):
        f = model.fluid
        kernel = get_kernel(f.kernel)
        w = kernel.norm(f.dim, f.h)
        k = ShiftingConstants()
        k.diffusivity = self.coefficient * f.h * f.v_max
        k.inv_w_dx = 1.0 / (w * kernel.shape(f.dx / kernel.support(f.h))[0])
        k.w0 = w * kernel.shape(0.0)[0]
        k.du_max = SHIFT_CAP * f.v_max
        return k

    def key(self, model) -> tuple:
        interfaces = sum(not phase.solid for phase in model.fluid.phases) > 1
        return (interfaces, self.free_surface)

    def hooks(self, model):
        sums = {"concentration_gradient": wp.vec3, "interface_normal": wp.vec3, **SHIFT_SUMS}
        if self.free_surface:
            sums.update(completeness=float, surface_normal=wp.vec3)
        interfaces, free_surface = self.key(model)
        return Hooks(sums=sums, begin=shift_begin, pair=shifting_pair(interfaces, free_surface),
                     finish=shifting_finish(free_surface))

    def stages(self, model) -> tuple:
        return (Stage(At.DRIFT, "drift", "particles", (shifting_drift,)),)
