"""The random stress, the fluctuation-dissipation partner of the viscous friction (seed, slide 3:
Landau-Lifshitz, covariance 2 mu kB T): the random pair force sqrt(2 kB T gamma_ij / dt) xi_ij,
xi_ij three zero-mean unit-variance numbers with xi_ji = -xi_ij, keeps the Gibbs state at kB T
stationary and conserves momentum pair by pair. Of the central viscous form it is one number
along the pair, sqrt(2 kB T gamma_ij / dt) xi_ij e_ij, and conserves angular momentum too."""

from dataclasses import dataclass
from functools import cache
from typing import Any
import math

import warp as wp

from warpsph.kernels.fluid import random_central_force, random_pair_force
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register


@wp.struct
class RandomStressConstants:
    kT: float  # thermal energy kB T [J]


@wp.func
def random_stress_begin(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.amplitude = wp.sqrt(2.0 * constants.random_stress.kT / control.dt[0])
    return sums


@cache
def random_stress(central: bool):
    """The ``pair`` hook: the partner of Morris's friction, or (``central``) of the central one."""

    @wp.func(name=f"random_stress_pair_{int(central)}")
    def random_stress_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
        if wp.static(central):
            sums.force += random_central_force(pair.gamma, sums.amplitude, pair.xi[0], pair.r_ij, pair.r)
        else:
            sums.force += random_pair_force(pair.gamma, sums.amplitude, pair.xi, pair.sign, constants.axes)
        return sums

    return random_stress_pair


@register
@dataclass(frozen=True)
class RandomStress(Term):
    """Thermal fluctuations of the momentum at kB T (every pair the viscosity acts on)."""

    name = "random_stress"
    requires = ("viscosity",)
    inputs = {"central": "viscosity.central"}
    pair_noise = True
    Constants = RandomStressConstants

    kT: float = 0.0  # thermal energy kB T [J]

    def key(self, model) -> tuple:
        return (bool(model.inputs(self)["central"]),)

    def check(self, model):
        if not (math.isfinite(self.kT) and self.kT > 0):
            raise ParameterError(f"parameter 'kT' = {self.kT!r} J is not allowed: must be > 0 (leave the random "
                                 "stress out at kT = 0)")

    def constants(self, model, device):
        k = RandomStressConstants()
        k.kT = self.kT
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(sums={"amplitude": float}, begin=random_stress_begin, pair=random_stress(self.key(model)[0]))
