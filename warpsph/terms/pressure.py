"""Pressure: the weakly compressible equation of state and the pressure force (seed, "SPH
discretization": dv_i/dt = -sum_j (P_j/n_j^2 + P_i/n_i^2) grad W_ij / m_i)."""

from dataclasses import dataclass
from typing import Any
import math

import numpy as np
import warp as wp

from warpsph.kernels.fluid import linear_pressure, pressure_acceleration, pressure_per_n2m, tait_pressure
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register

CFL_ACOUSTIC = 0.25  # dt <= 0.25 h / (c + v_max) (Morris et al. 1997)


@wp.struct
class PressureConstants:
    rho0: float  # reference density of the fluid [kg/m^d]; rho0 c^2 is every phase's bulk modulus
    c2: float  # sound speed squared [m^2/s^2]
    tait_gamma: float  # Tait exponent
    p_background: float  # background pressure [Pa]


@wp.func
def linear_state(i: int, particles: Any, constants: Any):
    """rho_i = m_i n_i and P_i = K (rho_i / rho0_k - 1) + P_b of particle i (phase k)."""
    rho = particles.mass[i] * particles.n[i]
    particles.rho[i] = rho
    k = constants.pressure
    particles.p[i] = linear_pressure(rho / constants.phase_rho0[particles.phase[i]], k.rho0, k.c2, k.p_background)


@wp.func
def tait_state(i: int, particles: Any, constants: Any):
    """rho_i = m_i n_i and the Tait pressure of particle i."""
    rho = particles.mass[i] * particles.n[i]
    particles.rho[i] = rho
    k = constants.pressure
    particles.p[i] = tait_pressure(rho / constants.phase_rho0[particles.phase[i]], k.rho0, k.c2, k.tait_gamma, k.p_background)


EQUATIONS_OF_STATE = {"linear": linear_state, "tait": tait_state}


@wp.func
def pressure_begin(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.coef_i = pressure_per_n2m(particles.p[i], sums.inv_ni, sums.inv_mi)
    return sums


@wp.func
def pressure_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    sums.acc += pressure_acceleration(sums.coef_i, pressure_per_n2m(pair.p_j, pair.inv_nj, sums.inv_mi), pair.grad_w)
    return sums


@wp.func
def pressure_virial(f: wp.vec3, pair: Any, sums: Any, particles: Any, constants: Any):
    per_n2m = pressure_per_n2m(pair.p_j, pair.inv_nj, sums.inv_mi)
    return f + particles.mass[sums.i] * pressure_acceleration(sums.coef_i, per_n2m, pair.grad_w)


@register
@dataclass(frozen=True)
class Pressure(Term):
    """The pressure of a weakly compressible fluid; every fluid model lists it."""

    name = "pressure"
    Constants = PressureConstants

    eos: str = "linear"  # equation of state: "linear" or "tait"
    p_background: float = 0.0  # background pressure [Pa]
    tait_gamma: float = 7.0  # Tait exponent

    def key(self, model) -> tuple:
        return (self.eos,)

    def check(self, model):
        if self.eos not in EQUATIONS_OF_STATE:
            raise ParameterError(f"parameter 'eos' = {self.eos!r} is not allowed: must be one of "
                                 f"{', '.join(EQUATIONS_OF_STATE)}")
        if not math.isfinite(self.p_background):
            raise ParameterError(f"parameter 'p_background' = {self.p_background!r} Pa is not allowed: must be finite")

    def dt_limits(self, model) -> dict:
        f = model.fluid
        sound_speed = f.sound_speed * math.sqrt(f.rho0 / f.lightest())  # the lightest phase's
        return {"acoustic CFL": CFL_ACOUSTIC * f.h / (sound_speed + f.v_max)}

    def constants(self, model, device):
        k = PressureConstants()
        k.rho0 = model.fluid.rho0
        k.c2 = model.fluid.sound_speed ** 2
        k.tait_gamma = self.tait_gamma
        k.p_background = self.p_background
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(sums={"coef_i": float}, begin=pressure_begin, pair=pressure_pair, virial=pressure_virial)

    def equation_of_state(self):
        """The ``@wp.func`` (i, particles, constants) that sets rho_i and P_i from n_i."""
        return EQUATIONS_OF_STATE[self.eos]

    def density(self, pressure, rho0_k, model):
        """The density [kg/m^d] of a phase of reference density ``rho0_k`` at ``pressure`` [Pa] above
        the background: the equation of state inverted (host side, numpy)."""
        bulk = model.fluid.rho0 * model.fluid.sound_speed ** 2
        if self.eos == "tait":
            return rho0_k * (1.0 + self.tait_gamma * np.asarray(pressure) / bulk) ** (1.0 / self.tait_gamma)
        return rho0_k * (1.0 + np.asarray(pressure) / bulk)
