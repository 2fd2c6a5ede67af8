"""Pairwise forces between phases (PF-SPH, Tartakovsky and Meakin 2005; seed, slide 18):
F_ij = s_ab phi(r_ij / h_int) r_ij / r_ij for r_ij < h_int, phi a shape of kernels.pairwise_force;
s_ab from the surface tension and the static contact angle (warpsph.pairwise_parameters)."""

from dataclasses import dataclass
from functools import cache
from typing import Any
import math

import numpy as np
import warp as wp

from warpsph.kernels.pairwise_force import SHAPES, pairwise_force
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register
from warpsph.terms.pressure import CFL_ACOUSTIC


@wp.struct
class PairwiseConstants:
    h_int: float  # interaction cut-off [m]
    inv_h_int: float  # 1 / h_int [1/m]
    strength: wp.array2d(dtype=float)  # s_ab [N], one row and column per phase


@cache
def pairwise_hook(shape: str):
    """The ``pair`` hook (and the virial's force) with the shape ``shape``."""
    phi = SHAPES[shape]

    @wp.func(name=f"pairwise_{shape}")
    def pairwise(pair: Any, sums: Any, particles: Any, constants: Any) -> wp.vec3:
        k = constants.pairwise
        return pairwise_force(k.strength[sums.phase_i, particles.phase[pair.j]], wp.static(phi)(pair.r * k.inv_h_int),
                              pair.r_ij, pair.r)

    @wp.func(name=f"pairwise_pair_{shape}")
    def pairwise_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
        if pair.r < constants.pairwise.h_int:
            sums.force += pairwise(pair, sums, particles, constants)
        return sums

    @wp.func(name=f"pairwise_virial_{shape}")
    def pairwise_virial(f: wp.vec3, pair: Any, sums: Any, particles: Any, constants: Any):
        if pair.r < constants.pairwise.h_int:
            f += pairwise(pair, sums, particles, constants)
        return f

    return pairwise_pair, pairwise_virial


@register
@dataclass(frozen=True)
class Pairwise(Term):
    """Attraction and repulsion between particles of each pair of phases."""

    name = "pairwise"
    Constants = PairwiseConstants

    shape: str = "cosine"  # "cosine" or "gaussian"
    strength: tuple = ((0.0,),)  # s_ab [N], one row and column per phase
    h_int: float = 0.0  # cut-off [m], at most the kernel support
    sigma: float = 0.0  # surface tension [N/m (3D), N (2D)], for the capillary time-step limit

    def key(self, model) -> tuple:
        return (self.shape,)

    def check(self, model):
        support = model.fluid.support
        if self.shape not in SHAPES:
            raise ParameterError(f"parameter 'shape' = {self.shape!r} is not allowed: must be one of {', '.join(SHAPES)}")
        if not 0 < self.h_int <= support * (1 + 1e-9):
            raise ParameterError(f"interaction cut-off h_int = {self.h_int:.4g} m is larger than the neighbour-search "
                                 f"radius (the kernel support {support:.4g} m) or not positive; "
                                 f"allowed: 0 < h_int <= {support:.4g} m")
        s = np.asarray(self.strength, dtype=float)
        phases = len(model.fluid.phases)
        if s.shape != (phases, phases) or not np.all(np.isfinite(s)):
            raise ParameterError(f"pairwise strengths: a {phases} x {phases} matrix of s_ab is needed, one per pair "
                                 f"of the {phases} phases; got shape {s.shape}")

    def dt_limits(self, model) -> dict:
        if self.sigma <= 0:
            return {}
        # capillary waves of wavelength ~h (Brackbill et al. 1992; Morris 2000)
        return {"capillary": CFL_ACOUSTIC * math.sqrt(model.fluid.lightest() * model.fluid.h ** 3
                                                      / (2 * math.pi * self.sigma))}

    def constants(self, model, device):
        k = PairwiseConstants()
        k.h_int = self.h_int
        k.inv_h_int = 1.0 / self.h_int
        k.strength = wp.array(np.asarray(self.strength, dtype=np.float32), dtype=float, device=device)
        return k

    def hooks(self, model) -> Hooks:
        pair, virial = pairwise_hook(self.shape)
        return Hooks(pair=pair, virial=virial)
