"""A uniform body force per unit mass g [m/s^2] (gravity, or the pressure gradient that drives a
channel)."""

from dataclasses import dataclass
from typing import Any
import math

import warp as wp

from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register

CFL_FORCE = 0.25  # dt <= 0.25 sqrt(h / |g|) (Monaghan 1992)


@wp.struct
class BodyForceConstants:
    g: wp.vec3  # [m/s^2]


@wp.func
def body_acceleration(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.acc += constants.body_force.g
    return sums


@register
@dataclass(frozen=True)
class BodyForce(Term):
    """dv_i/dt += g on every fluid particle."""

    name = "body_force"
    Constants = BodyForceConstants

    g: tuple = (0.0, 0.0, 0.0)  # [m/s^2]

    def check(self, model):
        if len(self.g) != 3 or not all(math.isfinite(v) for v in self.g):
            raise ParameterError(f"parameter 'g' = {self.g!r} m/s^2 is not allowed: must be three finite components")

    def dt_limits(self, model) -> dict:
        g = math.sqrt(sum(v * v for v in self.g))
        return {"body force": CFL_FORCE * math.sqrt(model.fluid.h / g)} if g > 0 else {}

    def constants(self, model, device):
        k = BodyForceConstants()
        k.g = wp.vec3(*self.g)
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(finish=body_acceleration)
