"""Number density by the continuity equation (seed: dn_i/dt = sum_j (v_i - v_j) . grad W_ij),
summed in the force pass's loop and integrated by explicit Euler, so that a step needs no
density pass; n is summed afresh at every list build. Where a term shifts the drift to v + du
(the transport velocity, particle shifting), n follows the particles: v + du in place of v."""

from dataclasses import dataclass
from typing import Any

import warp as wp

from warpsph.kernels.integrate import euler
from warpsph.terms.base import At, Field, Hooks, Stage, Term, register
from warpsph.terms.shifted_drift import SHIFT_SUMS, shift_begin


def shifted(model) -> bool:
    """Whether a term of ``model`` shifts the drift (it has the field shift_velocity)."""
    return any(f.name == "shift_velocity" for t in model.terms for f in t.fields)


@wp.func
def continuity_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    sums.dn += wp.dot(pair.v_ij, pair.grad_w)
    return sums


@wp.func
def shifted_continuity_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    # dn_i/dt = sum_j (v_i + du_i - v_j - du_j) . grad W_ij (du_j = 0 for a solid)
    du_j = particles.shift_velocity[pair.j]
    sums.dn += wp.dot(pair.v_ij, pair.grad_w) + wp.dot(sums.du_i, pair.grad_w) - wp.dot(du_j, pair.grad_w)
    return sums


@wp.func
def continuity_euler(i: int, particles: Any, constants: Any, control: Any):
    """n_i += dt dn_i/dt of a fluid particle, the rate of the last force pass."""
    if constants.phase_solid[particles.phase[i]] == 0:
        particles.n[i] = euler(particles.n[i], particles.dndt[i], control.dt[0])


@wp.func
def continuity_finish(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    particles.dndt[i] = sums.dn
    return sums


@register
@dataclass(frozen=True)
class Continuity(Term):
    """n_i from dn_i/dt instead of a density summation at every step."""

    name = "continuity"
    fields = (Field("n", float, "m-d", "number density", halo="density", output="number_density"),
              Field("dndt", float, "m-d s-1", "dn/dt of the last force pass (checkpointed: the next step takes it)"))

    def key(self, model) -> tuple:
        return (shifted(model),)

    def hooks(self, model) -> Hooks:
        if shifted(model):
            return Hooks(sums={"dn": float, **SHIFT_SUMS}, begin=shift_begin, pair=shifted_continuity_pair,
                         finish=continuity_finish)
        return Hooks(sums={"dn": float}, pair=continuity_pair, finish=continuity_finish)

    def stages(self, model) -> tuple:
        density = ("n", "rho", "p")
        return (Stage(At.DENSITY, "euler", "particles", (continuity_euler,)),
                Stage(At.DENSITY, "state", "core", ("state_from_n",), halo=density),
                Stage(At.BUILD, "summation", "core", ("number_density",), halo=density))
