"""Thermal noise at interfaces (issue 44): the fluid beside a PF-SPH interface is at kB T in every
layer, on both sides (2D; the 3D slab is ``warpsph validate interface-temperature``); with the
random stress left out of the a-b pairs the layers next to the interfaces run cold; a kB T whose
thermal speed reaches the capillary speed is refused. The normal pressure across the slab's
interfaces at kB T is flat (Irving and Kirkwood's line distribution, checked against brute force;
the 3D slab with both shapes is ``warpsph validate kirkwood-buff-3d``)."""

import dataclasses
from typing import Any

import h5py
import numpy as np
import pytest
import warp as wp

from warpsph.kernels.fluid import random_pair_force
from warpsph.measure import block_mean, normal_pressure_profile
from warpsph.model import Model
from warpsph.params import ParameterError, resolve
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.scenarios.multiphase import FLAT_BOUND, frame_stresses, second_half
from warpsph.studies.interfaces import fitted, thermal_slab_overrides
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
    # the second 0.90-0.93. With the noise every check of the slab passes: sigma_KB within 5% (measured
    # 0.032 off), P_N(y) within 3 standard errors of its mean in every layer (measured 2.25), which each
    # particle's virial put in its own layer misses by many (measured 62.5)
    for a_b_noise, frames in ((True, 300), (False, 80)):
        scenario, over = thermal_slab(2, 24, 48, frames, a_b_noise)
        res = run(scenario, over, out_dir=str(tmp_path / str(a_b_noise)), device="cpu", quiet=True,
                  log=lambda *_: None)
        r = res.results
        print(f"\na-b noise {a_b_noise}: fluid a's layers {np.round(r['a_temperature'], 3).tolist()}, fluid b's "
              f"{np.round(r['b_temperature'], 3).tolist()}, bulk {np.round(r['bulk_temperature'], 3).tolist()}; "
              "checks: " + "; ".join(f"{c.value:.3g} (bound {c.bound:g})" for c in res.checks))
        thermal = res.checks[-1]
        assert thermal.passed == a_b_noise, thermal
        if a_b_noise:
            assert all(c.passed for c in res.checks), res.checks
            assert virial_at_particles(scenario, over, tmp_path / "True" / "slab.h5") > 2 * FLAT_BOUND


def virial_at_particles(scenario, over: dict, path) -> float:
    """The largest |P_N(y) - <P_N>| / standard error of the slab run at ``path`` with each particle's
    virial put in its own layer instead of along its pairs' lines (a profile that is not flat)."""
    p = resolve(scenario.params, over)
    area = p["n_x"] * p["dx"]
    with h5py.File(path) as frames:
        later = second_half(frames["particles/all/position/time"][:])
        y = frames["particles/all/position/value"][later][..., 1]
        stresses = frame_stresses(scenario.setup(p), frames, later)
    layers = [np.bincount(np.minimum((yk / p["dx"]).astype(int), p["n_y"] - 1), kinetic[:, 1] + virial[:, 1],
                          p["n_y"]) / (area * p["dx"]) for yk, (kinetic, virial, _) in zip(y, stresses)]
    mean, error = block_mean(np.array(layers))
    deviation = float(np.max(np.abs(mean - mean.mean()) / error))
    print(f"the virial at the particles: P_N(y) off its mean by up to {deviation:.1f} standard errors")
    return deviation


def test_a_thermal_speed_at_the_capillary_speed_is_refused():
    slab = get_scenario("slab")
    fluid = slab.setup(resolve(slab.params, {})).model.fluid
    kT = fluid.rho0 * fluid.dx ** 2 * fluid.v_max ** 2
    with pytest.raises(ParameterError, match=r"parameter 'kT' = .* J is not allowed: its thermal speed .* reaches the "
                                             r"capillary speed"):
        slab.setup(resolve(slab.params, {"kT": 1.01 * kT}))


def line_distribution(x, length: float, area: float, bins: int, cut: float) -> np.ndarray:
    """P_N [Pa] of points in a periodic square of side ``length`` with the central pair force
    F = (1 - r / cut)^2 (r - cut / 3) r_ij / r, each pair's r_y F_y / |r_y| spread along its
    segment over the layers it crosses (Irving and Kirkwood's line), by brute force."""
    width, out = length / bins, np.zeros(bins)
    for i in range(len(x)):
        for j in range(i + 1, len(x)):
            r_ij = x[i] - x[j]
            r_ij -= length * np.round(r_ij / length)
            r = np.hypot(*r_ij)
            if r >= cut or r_ij[1] == 0:
                continue
            f_y = (1 - r / cut) ** 2 * (r - cut / 3) * r_ij[1] / r
            lo, hi = sorted((x[i, 1], x[i, 1] - r_ij[1]))
            for k in range(int(np.floor(lo / width)), int(np.floor(hi / width)) + 1):
                overlap = min(hi, (k + 1) * width) - max(lo, k * width)
                out[k % bins] += f_y * np.sign(r_ij[1]) * overlap / (area * width)
    return out


def test_the_normal_pressure_profile_is_irving_and_kirkwoods_line_distribution():
    # warpsph.measure.normal_pressure_profile from the particles' force sums and virials against the
    # line distribution of every pair by brute force: 150 random points, a force that changes sign
    length, cut, bins = 1.0, 0.2, 16
    x = np.random.default_rng(4).random((150, 2)) * length
    force, virial = np.zeros(len(x)), np.zeros(len(x))
    for i in range(len(x)):
        r_ij = x[i] - x
        r_ij -= length * np.round(r_ij / length)
        r = np.hypot(r_ij[:, 0], r_ij[:, 1])
        near = (r > 0) & (r < cut)
        f_y = (1 - r[near] / cut) ** 2 * (r[near] - cut / 3) * r_ij[near, 1] / r[near]
        force[i], virial[i] = f_y.sum(), 0.5 * np.sum(r_ij[near, 1] * f_y)
    kinetic = np.random.default_rng(5).random(len(x))
    measured = normal_pressure_profile(x[:, 1], kinetic + virial, virial, force, length, length, bins)
    layer = (x[:, 1] / (length / bins)).astype(int)
    expected = line_distribution(x, length, length, bins, cut) + np.bincount(layer, kinetic, bins) / (length / bins)
    # the same float64 sums taken in another order: equal to round-off (a wrong sign, a plane's share of the
    # layer or the offset P(0) is off by order 1)
    np.testing.assert_allclose(measured, expected, rtol=1e-10, atol=1e-12 * np.abs(expected).max())


def test_the_sigma_fit_ends_before_a_fall_of_twenty_percent():
    """surface-tension-temperature fits the temperatures, coldest first, up to the last whose sigma
    is within 20% of the coldest's (the issue's range), in any order they were measured."""
    runs = [{"kT_over_n_eps": x, "mean_sigma_over_prescribed": s}
            for x, s in ((0.1, 0.85), (0.005, 1.0), (0.05, 0.95), (0.15, 0.79), (0.2, 0.9))]
    assert [r["kT_over_n_eps"] for r in fitted(runs)] == [0.005, 0.05, 0.1]
