"""Density diffusion (delta-SPH; Molteni and Colagrossi 2009, CPC 180, 861; Antuono et al. 2010,
CPC 181, 532): the continuity equation takes a Laplacian of the number density,

    dn_i/dt += delta h c sum_j 2 (n_i - n_j) (r_ij . grad W_ij) / r_ij^2 V_j,

which damps the acoustic noise of n that the continuity equation otherwise keeps (delta = 0.1
is usual). It acts between fluid particles, not with solid neighbours (a wall's n is not the
fluid's). It refuses two fluids: across their interface n jumps with the Laplace pressure, and a
PF-SPH drop with it lost that jump (3.9 sigma / R for sigma / R after 3000 steps, R = 10 dx; by the
continuity equation alone the drop went unstable). It is Molteni and Colagrossi's form, without
Antuono's correction of the hydrostatic gradient: where a body force holds a density gradient
against a wall or a free surface, the truncated sum diffuses it. It damps density fluctuations
that no noise partners, so it refuses the random stress (kT > 0)."""

from dataclasses import dataclass
from typing import Any
import math

import warp as wp

from warpsph.kernels.arithmetic import divide
from warpsph.kernels.fluid import density_diffusion_rate
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register


@wp.struct
class DensityDiffusionConstants:
    coefficient: float  # delta h c [m^2/s]
    eta2: float  # (0.1 h)^2: keeps 1/r^2 finite [m^2]


@wp.func
def density_diffusion_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    if not pair.solid:
        k = constants.density_diffusion
        sums.dn += density_diffusion_rate(k.coefficient, divide(1.0, sums.inv_ni), divide(1.0, pair.inv_nj), pair.inv_nj,
                                          pair.r_ij, pair.grad_w, k.eta2)
    return sums


@register
@dataclass(frozen=True)
class DensityDiffusion(Term):
    """A diffusion of the number density of strength ``delta`` in the continuity equation."""

    name = "density_diffusion"
    conflicts = {"pairwise": "density diffusion does not hold the Laplace pressure jump at a fluid-fluid interface: "
                             "with two fluids set delta = 0",
                 "random_stress": "density diffusion damps density fluctuations that no noise balances: it cannot "
                                  "run with kT > 0"}
    requires = ("continuity",)
    Constants = DensityDiffusionConstants

    delta: float = 0.1

    def check(self, model):
        if not (math.isfinite(self.delta) and 0 < self.delta <= 1):
            raise ParameterError(f"parameter 'delta' = {self.delta!r} is not allowed: must be in (0, 1]")

    def constants(self, model, device):
        f = model.fluid
        k = DensityDiffusionConstants()
        k.coefficient = self.delta * f.h * f.sound_speed
        k.eta2 = (0.1 * f.h) ** 2
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(pair=density_diffusion_pair)
