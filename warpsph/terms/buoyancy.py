"""Solutal buoyancy in the Boussinesq form: rho = rho0 (1 + beta (C - C_ref)) enters only as the
body force g beta (C - C_ref) on each fluid particle; the masses and the equation of state are
those of rho0 (seed: "giant fluctuations ... gravity").

C_ref may vary linearly in space, C_ref(x) = c_ref + grad C_ref . x: a steady background profile
(the linear one between walls that hold C) is then held out of the force with its hydrostatic
pressure, which is exact in the Boussinesq equations (the pressure absorbs it) and leaves the
solids nothing to balance (the walls' extrapolated pressure takes the body force g alone)."""

from dataclasses import dataclass
from typing import Any
import math

import warp as wp

from warpsph.kernels.solute import boussinesq_acceleration
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register
from warpsph.terms.body_force import CFL_FORCE


@wp.struct
class BuoyancyConstants:
    g: wp.vec3  # gravity [m/s^2]
    beta: float  # solutal expansion coefficient (1 / rho0) d rho / d C
    c_ref: float  # reference mass fraction at x = 0, where the buoyancy vanishes
    c_ref_gradient: wp.vec3  # grad C_ref [1/m]


@wp.func
def buoyancy_acceleration(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    k = constants.buoyancy
    c_ref = k.c_ref + wp.dot(k.c_ref_gradient, particles.x[i])
    sums.acc += boussinesq_acceleration(k.g, k.beta, particles.conc[i], c_ref)
    return sums


@register
@dataclass(frozen=True)
class Buoyancy(Term):
    """dv_i/dt += g beta (C_i - C_ref(x_i)) on every fluid particle (the solute's density; the fluid
    of rho0 bears no weight of its own: its hydrostatic pressure is not modelled). A gradient of
    C_ref lies along the solids' normals, not along a periodic axis."""

    name = "buoyancy"
    requires = ("diffusion",)
    Constants = BuoyancyConstants

    g: tuple = (0.0, 0.0, 0.0)  # [m/s^2]
    beta: float = 0.0
    c_ref: float = 0.0
    c_ref_gradient: tuple = (0.0, 0.0, 0.0)  # [1/m]

    def check(self, model):
        if len(self.g) != 3 or not all(math.isfinite(v) for v in self.g):
            raise ParameterError(f"parameter 'g' = {self.g!r} m/s^2 is not allowed: must be three finite components")
        if not (math.isfinite(self.c_ref) and 0.0 <= self.c_ref <= 1.0):
            raise ParameterError(f"parameter 'c_ref' = {self.c_ref!r} is not allowed: a mass fraction, 0 <= C_ref <= 1")
        if len(self.c_ref_gradient) != 3 or not all(math.isfinite(v) for v in self.c_ref_gradient):
            raise ParameterError(f"parameter 'c_ref_gradient' = {self.c_ref_gradient!r} 1/m is not allowed: must be "
                                 "three finite components")
        # rho / rho0 at C = 0 or 1, C_ref that at x = 0
        lowest = 1 + min(-self.beta * self.c_ref, self.beta * (1 - self.c_ref))
        if not (math.isfinite(self.beta) and lowest > 0):
            allowed = (-1 / (1 - self.c_ref) if self.c_ref < 1 else -math.inf, 1 / self.c_ref if self.c_ref > 0
                       else math.inf)
            raise ParameterError(f"parameter 'beta' = {self.beta!r} is not allowed: rho = rho0 (1 + beta (C - "
                                 f"{self.c_ref:g})) falls to {lowest:.3g} rho0 for C in [0, 1]; allowed: "
                                 f"{allowed[0]:.4g} < beta < {allowed[1]:.4g}")

    def dt_limits(self, model) -> dict:
        a = math.sqrt(sum(v * v for v in self.g)) * abs(self.beta) * max(self.c_ref, 1 - self.c_ref)
        return {"buoyancy": CFL_FORCE * math.sqrt(model.fluid.h / a)} if a > 0 else {}

    def constants(self, model, device):
        k = BuoyancyConstants()
        k.g = wp.vec3(*self.g)
        k.beta = self.beta
        k.c_ref = self.c_ref
        k.c_ref_gradient = wp.vec3(*self.c_ref_gradient)
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(finish=buoyancy_acceleration)
