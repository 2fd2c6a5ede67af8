"""Advection-diffusion of a solute mass fraction C (seed, nonlocal diffusion equation) as a pair
conductance: m_i dC_i/dt = -sum_j kappa_ij (C_i - C_j), kappa_ij = -D (rho_i + rho_j)
(r_ij . grad W_ij) / ((r_ij^2 + eta^2) n_i n_j). Solid particles are impermeable: they take no
part. C moves with the particles (its advection); explicit Euler after the second kick."""

from dataclasses import dataclass
from typing import Any
import math

import warp as wp

from warpsph.kernels.fluid import pair_conductance
from warpsph.kernels.integrate import euler
from warpsph.params import ParameterError
from warpsph.terms.base import At, Field, Hooks, Stage, Term, register
from warpsph.terms.viscosity import CFL_VISCOUS, ETA2


@wp.struct
class DiffusionConstants:
    diffusivity: float  # D [m^2/s]
    eta2: float  # regulariser of 1 / r_ij^2 [m^2]


@wp.func
def diffusion_begin(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.c_i = particles.conc[i]
    return sums


@wp.func
def diffusion_conductance(pair: Any, sums: Any, particles: Any, constants: Any, control: Any):
    if not pair.solid:
        k = constants.diffusion
        pair.kappa = pair_conductance(k.diffusivity, sums.rho_i, particles.rho[pair.j], sums.inv_ni, pair.inv_nj,
                                      pair.r_ij, pair.grad_w, k.eta2)
    return pair


@wp.func
def diffusion_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    if not pair.solid:
        sums.flux -= pair.kappa * (sums.c_i - particles.conc[pair.j])
    return sums


@wp.func
def diffusion_finish(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    particles.dcdt[i] = sums.flux * sums.inv_mi
    return sums


@wp.func
def solute_euler(i: int, particles: Any, constants: Any, control: Any):
    """C_i += dt dC_i/dt of a fluid particle, after the force pass that gave the rate."""
    if constants.phase_solid[particles.phase[i]] == 0:
        particles.conc[i] = euler(particles.conc[i], particles.dcdt[i], control.dt[0])


@register
@dataclass(frozen=True)
class Diffusion(Term):
    """A diffusing solute; its random partner is warpsph.terms.random_flux."""

    name = "diffusion"
    fields = (Field("conc", float, "", "solute mass fraction C", halo="drift", output="concentration"),
              Field("dcdt", float, "s-1", "dC/dt of the last force pass (checkpointed: the next step takes it)"))
    Constants = DiffusionConstants

    diffusivity: float = 0.0  # D [m^2/s]

    def check(self, model):
        if not (math.isfinite(self.diffusivity) and self.diffusivity > 0):
            raise ParameterError(f"parameter 'diffusivity' = {self.diffusivity!r} m^2/s is not allowed: must be > 0")

    def dt_limits(self, model) -> dict:
        return {"diffusive": CFL_VISCOUS * model.fluid.h ** 2 / self.diffusivity}

    def constants(self, model, device):
        k = DiffusionConstants()
        k.diffusivity = self.diffusivity
        k.eta2 = ETA2 * model.fluid.h ** 2
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(sums={"c_i": float, "flux": float}, pair_fields={"kappa": float},
                     begin=diffusion_begin, prepare=diffusion_conductance, pair=diffusion_pair, finish=diffusion_finish)

    def stages(self, model) -> tuple:
        return (Stage(At.END, "euler", "particles", (solute_euler,)),)
