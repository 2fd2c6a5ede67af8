"""Thermal noise at interfaces (issue 44): the fluid beside a PF-SPH interface is at kB T in every
layer, on both sides (2D; the 3D slab is ``warpsph validate interface-temperature``); with the
random stress left out of the a-b pairs the layers next to the interfaces run cold; a kB T whose
thermal speed reaches the capillary speed is refused."""

import dataclasses
from typing import Any

import numpy as np
import pytest
import warp as wp

from warpsph.kernels.fluid import random_pair_force
from warpsph.model import Model
from warpsph.params import ParameterError, resolve
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.studies.interfaces import thermal_slab_overrides
from warpsph.terms import Hooks, register
from warpsph.terms.random_stress import RandomStress


@wp.func
def like_pairs_amplitude(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.amplitude = wp.sqrt(2.0 * constants.like_pairs_noise.kT / control.dt[0])
    return sums


@wp.func
def like_pairs_noise(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    if sums.phase_i == particles.phase[pair.j]:  # the a-b pairs keep their friction, not its noise
        sums.force += random_pair_force(pair.gamma, sums.amplitude, pair.xi, pair.sign, constants.axes)
    return sums


@register
@dataclasses.dataclass(frozen=True)
class LikePairsNoise(RandomStress):
    """The random stress on a-a and b-b pairs only: a broken fluctuation-dissipation balance at the interfaces."""

    name = "like_pairs_noise"

    def hooks(self, model) -> Hooks:
        return Hooks(sums={"amplitude": float}, begin=like_pairs_amplitude, pair=like_pairs_noise)


def thermal_slab(dim: int, n_x: int, n_y: int, frames: int, a_b_noise: bool = True):
    """(scenario, overrides) of the slab at a thermal speed of 0.1 the capillary speed
    (warpsph.studies.interfaces); with ``a_b_noise`` False, the noise of the a-b pairs left out."""
    slab = get_scenario("slab")

    def setup(p):
        s = slab.setup(p)
        if not a_b_noise:
            terms = [LikePairsNoise(kT=t.kT) if isinstance(t, RandomStress) else t for t in s.model.terms]
            s = dataclasses.replace(s, model=Model(fluid=s.model.fluid, terms=terms))
        return s

    return dataclasses.replace(slab, setup=setup), thermal_slab_overrides(dim, n_x, n_y, frames)


@pytest.mark.slow
def test_the_fluid_beside_an_interface_is_at_kT_in_2d_and_not_without_the_a_b_noise(tmp_path):
    # 2D, 24 x 48, 300 frames: m <v_a^2> / kB T in the four layers on each side of the two interfaces
    # and in the bulk, each component, within 3% (measured 0.985 ... 1.026, standard errors about
    # 1%); without the a-b pairs' noise (80 frames) the first layers on either side read 0.64-0.66,
    # the second 0.90-0.93
    for a_b_noise, frames in ((True, 300), (False, 80)):
        scenario, over = thermal_slab(2, 24, 48, frames, a_b_noise)
        res = run(scenario, over, out_dir=str(tmp_path / str(a_b_noise)), device="cpu", quiet=True,
                  log=lambda *_: None)
        r = res.results
        print(f"\na-b noise {a_b_noise}: fluid a's layers {np.round(r['a_temperature'], 3).tolist()}, fluid b's "
              f"{np.round(r['b_temperature'], 3).tolist()}, bulk {np.round(r['bulk_temperature'], 3).tolist()}")
        thermal = res.checks[-1]
        assert thermal.passed == a_b_noise, thermal


def test_a_thermal_speed_at_the_capillary_speed_is_refused():
    slab = get_scenario("slab")
    fluid = slab.setup(resolve(slab.params, {})).model.fluid
    kT = fluid.rho0 * fluid.dx ** 2 * fluid.v_max ** 2
    with pytest.raises(ParameterError, match=r"parameter 'kT' = .* J is not allowed: its thermal speed .* reaches the "
                                             r"capillary speed"):
        slab.setup(resolve(slab.params, {"kT": 1.01 * kT}))
