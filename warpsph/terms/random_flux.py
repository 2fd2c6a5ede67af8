"""The random solute flux, the fluctuation-dissipation partner of the diffusion term (seed,
slide 3: covariance 2 m0 D C(1 - C) rho): sqrt(2 m0 C(1 - C) kappa_ij / dt) xi_ij, C the pair's
mean, antisymmetric pair by pair, so sum_i m_i C_i is conserved exactly."""

from dataclasses import dataclass
from typing import Any
import math

import warp as wp

from warpsph.kernels.fluid import random_diffusion_flux
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register


@wp.struct
class RandomFluxConstants:
    solute_mass: float  # molecular mass m0 of the solute [kg]


@wp.func
def random_flux_begin(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.dt = control.dt[0]
    return sums


@wp.func
def random_flux_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    if not pair.solid:
        sums.flux += random_diffusion_flux(pair.kappa, constants.random_flux.solute_mass, sums.c_i, particles.conc[pair.j],
                                           sums.dt, pair.xi[3], pair.sign)
    return sums


@register
@dataclass(frozen=True)
class RandomFlux(Term):
    """Thermal fluctuations of the solute (molecules of mass m0)."""

    name = "random_flux"
    requires = ("diffusion",)
    pair_noise = True
    Constants = RandomFluxConstants

    solute_mass: float = 0.0  # m0 [kg]

    def check(self, model):
        if not (math.isfinite(self.solute_mass) and self.solute_mass > 0):
            raise ParameterError(f"parameter 'solute_mass' = {self.solute_mass!r} kg is not allowed: must be > 0")

    def constants(self, model, device):
        k = RandomFluxConstants()
        k.solute_mass = self.solute_mass
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(sums={"dt": float}, begin=random_flux_begin, pair=random_flux_pair)
