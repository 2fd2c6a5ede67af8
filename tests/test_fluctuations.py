"""Fluctuating hydrodynamics: exact conservation by the noise, equipartition, Gaussian velocities,
transverse-mode decay at nu k^2, flat concentration structure factor, reproducible noise."""

import numpy as np
import pytest

from warpsph.params import ParameterError, resolve
from warpsph.run import run, solver_for
from warpsph.scenarios import get_scenario

QUIET = {"quiet": True, "log": lambda *_: None}


def run_scenario(name, tmp_path, device="cpu", **overrides):
    return run(get_scenario(name), overrides, out_dir=str(tmp_path), device=device, **QUIET)


def test_noise_conserves_momentum_and_solute_mass(device):
    solver, _, setup = solver_for("concentration_box", {"kT": 4.11e-21}, device)
    state = solver.state
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)
    m = state.mass.numpy().astype(np.float64)
    solute0 = m @ state.conc.numpy()
    for step in range(1000):
        solver.advance(dt, step, 1)
    solver.check()
    v = state.v.numpy().astype(np.float64)
    momentum = np.linalg.norm(m @ v) / (m @ np.linalg.norm(v, axis=1))
    solute = m @ state.conc.numpy().astype(np.float64)
    # every pair's noise is antisymmetric bit for bit; what remains is float32 rounding of the
    # per-particle sums (~1e-7 each): 1e-6 relative over 1000 steps
    assert momentum < 1e-6, momentum
    assert abs(solute - solute0) / solute0 < 1e-6
    assert np.std(state.conc.numpy()) > 0.01  # the noise did act: std(C) -> sqrt(C(1-C)/N_m) = 0.0145


@pytest.mark.parametrize("dim,n_side,form", [(2, 16, "morris"), (3, 7, "morris"), (2, 16, "central")])
def test_equipartition_and_gaussian_velocities(dim, n_side, form, tmp_path):
    # the central form's noise is one number along each pair, xi_ji = xi_ij: drawn antisymmetric like
    # Morris's (xi_ji = -xi_ij), its pair forces would push i and j the same way and heat the box to 3 kB T
    res = run_scenario("thermal_box", tmp_path, dim=dim, n_side=n_side, viscous_form=form).results
    # statistical error of m<v_a^2>/kT per component: sqrt(2 / samples), samples = N frames, the
    # frames spaced beyond the particle velocity correlation time (8 steps); the tolerance 3% is
    # over four times it (2D: 0.6%, 3D: 0.5%)
    se = np.sqrt(2.0 / (n_side**dim * res["frames_used"]))
    assert 4 * se < 0.03
    assert np.all(np.abs(res["temperature_over_kT"] - 1.0) < 0.03), res["temperature_over_kT"]
    assert res["ks_p_value"] > 0.01  # Kolmogorov-Smirnov against N(0, kT/m) does not reject


@pytest.mark.slow
def test_transverse_modes_decay_at_nu_k2(tmp_path):
    # 12 x 12 box: tau = 1/(nu k1^2) = 3.65e-6 s; frames every tau/6 for 1100 tau. The estimator's
    # relative error is about sqrt(11/frames)/ (modes)^1/2 ~ 3%; the discrete operator's own
    # dispersion at k1 h = 0.52 is -1.6% (a deterministic shear wave decays at 0.984 nu k^2)
    res = run_scenario("thermal_box", tmp_path, n_side=12, t_end=4.0e-3, frames=6600, t_equilibrate=0.02).results
    print(f"\nnu fitted / nu at |k| = k1, sqrt(2) k1: {res['nu_fit'] / 1e-6}")
    assert np.all(np.abs(res["nu_fit"] / 1e-6 - 1.0) < 0.10)


@pytest.mark.slow
def test_concentration_structure_factor_is_flat(tmp_path):
    # dt = half the diffusive limit: explicit Euler inflates S_cc(k) by 1 / (1 - lambda(k) dt / 2),
    # lambda(k) ~ D k^2 the mode's decay rate: at dt = the limit that is +9% at the largest k
    # (k h = 1.2), at half of it +4.5% (measured: upper half of k +9.2% and +4.9%)
    res = run_scenario("concentration_box", tmp_path, t_end=1e-3, frames=1000, dt=6.25e-8).results
    ratio, k = res["s_cc_over_prediction"], res["k"]
    low = k <= np.median(k)
    print(f"\nS_cc / (C0 (1 - C0) / N_m): mean {ratio.mean():.3f}, lower half of k {ratio[low].mean():.3f}, "
          f"upper half {ratio[~low].mean():.3f}")
    # 24 wavevectors over 800 frames; mode k decorrelates in 1/(D k^2), 6.5 frames at the smallest
    # k: the statistical error of the mean is ~2%, of each half ~3% (lower) and ~1.5% (upper)
    assert abs(ratio.mean() - 1.0) < 0.10
    assert abs(ratio[low].mean() - 1.0) < 0.10 and abs(ratio[~low].mean() - 1.0) < 0.10  # flat in k
    assert res["solute_mass_drift"] < 1e-6


def test_same_seed_same_run_other_seed_other_run_restart_same_noise(tmp_path):
    base = {"t_end": "2e-5", "frames": "4"}  # 160 steps
    a = run_scenario("thermal_box", tmp_path / "a", **base, seed="5")
    b = run_scenario("thermal_box", tmp_path / "b", **base, seed="5")
    c = run_scenario("thermal_box", tmp_path / "c", **base, seed="6")
    assert np.array_equal(a.final["v"], b.final["v"])
    assert not np.array_equal(a.final["v"], c.final["v"])
    sc = get_scenario("thermal_box")
    half = run(sc, {**base, "seed": "5"}, out_dir=str(tmp_path / "d"), device="cpu", stop_step=a.steps // 2, **QUIET)
    resumed = run(sc, {**base, "seed": "5"}, out_dir=str(tmp_path / "d"), device="cpu", restart=half.checkpoint,
                  **QUIET)
    assert np.array_equal(resumed.final["v"], a.final["v"])


@pytest.mark.parametrize("name, overrides, message", [
    ("thermal_box", {"kT": "-1e-21"}, r"parameter 'kT' = -1e-21 \[J\] is not allowed: must be >= 0"),
    ("concentration_box", {"diffusivity": "-1e-9"}, r"parameter 'diffusivity' = -1e-09 \[m\^2/s\] is not allowed"),
    ("concentration_box", {"c0": "1.5"}, r"parameter 'c0' = 1.5 is not allowed: must be >= 0 and <= 1"),
])
def test_bad_noise_parameters(name, overrides, message, tmp_path):
    with pytest.raises(ParameterError, match=message):
        run_scenario(name, tmp_path, **overrides)


def test_kT_zero_compiles_the_noise_out():
    sc = get_scenario("thermal_box")
    assert not sc.setup(resolve(sc.params, {"kT": 0.0})).model.has("random_stress")
    assert sc.setup(resolve(sc.params, {})).model.has("random_stress")
