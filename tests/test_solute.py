"""The solute at walls and its buoyancy (warpsph.terms.solute_walls, warpsph.terms.buoyancy): the
scenes' physics at small sizes (scenarios/solute.py; the studies solute-walls, solute-modes and
internal-waves run them at their sizes), the noise of the random flux against the random stress,
and bad input named before any work."""

import dataclasses

import numpy as np
import pytest

from warpsph.model import Model
from warpsph.params import ParameterError
from warpsph.run import run, solver_for
from warpsph.scenarios import get_scenario
from warpsph.terms.buoyancy import Buoyancy
from warpsph.terms.solute_walls import SoluteWalls

QUIET = {"quiet": True, "log": lambda *_: None}


def run_scene(name, tmp_path, **overrides):
    res = run(get_scenario(name), overrides, out_dir=str(tmp_path), device="cpu", **QUIET)
    return res.results, res.checks


@pytest.mark.parametrize("walls", ["dirichlet", "neumann", "mixed"])
def test_the_slowest_mode_decays_and_the_profile_settles_3d(walls, tmp_path):
    # 3D, 10 across: the 2D defaults run in test_defaults, the three resolutions in the study
    results, checks = run_scene("solute_channel", tmp_path, dim=3, n_across=10, walls=walls)
    assert all(c.passed for c in checks), [c.line() for c in checks]


def test_a_neumann_wall_conserves_the_solute_over_1e4_steps(tmp_path):
    # 36 decay times at 20 across: 23,364 steps, more than the 1e4
    results, checks = run_scene("solute_channel", tmp_path, walls="neumann", decay_times=36.0, frames=12)
    assert results["solute_drift"] < 1e-6, results["solute_drift"]


def test_the_variance_check_fails_where_explicit_euler_inflates_the_variance(tmp_path):
    # the scene's check can fail: at the full diffusive limit explicit Euler inflates the variance
    # past its 5% in every layer (at the default tenth of the limit it passes: test_defaults)
    results, checks = run_scene("solute_wall_noise", tmp_path, dt_over_limit=1.0, frames=100, steps_per_frame=10)
    assert not checks[0].passed
    assert np.all(results["variance_over_prediction"] > 1.05)


def noise_samples(overrides, steps=40):
    """(a, dC/dt) of a lattice at rest with uniform C, the forces of ``steps`` steps' noise: the
    random stress and the random flux alone (the deterministic parts vanish there)."""
    solver, _, setup = solver_for("concentration_box", overrides, "cpu")
    dt = min(setup.model.dt_limits().values())
    a, rate = [], []
    for step in range(steps):
        solver.set_clock(dt, step)
        solver.number_density()
        solver.after_density()
        solver.acceleration()
        a.append(solver.state.a.numpy()[:, :2].astype(np.float64))
        rate.append(solver.state.dcdt.numpy().astype(np.float64))
    return np.concatenate(a), np.concatenate(rate), solver, setup, dt


def spike_rate(setup, field, value):
    """sum_j of the pair coefficient of one particle (kappa_ij, or gamma_ij): its rate of change when
    it alone holds ``value`` of ``field`` (conc: C = 1; v: v = (1, 0, 0)), m_i d/dt = -sum_j k_ij."""
    model = Model(fluid=setup.model.fluid, terms=[t for t in setup.model.terms
                                                  if t.name not in ("random_flux", "random_stress")])
    scene = dataclasses.replace(get_scenario("concentration_box"), setup=lambda p: dataclasses.replace(
        setup, model=model, particles={**setup.particles, field: value}))
    solver, _, _ = solver_for(scene, {}, "cpu")
    solver.initialise(min(model.dt_limits().values()))
    held = np.argmax(solver.state.conc.numpy() if field == "conc" else solver.state.v.numpy()[:, 0])  # the solver's order
    m = solver.state.mass.numpy()[held]
    return -m * (solver.state.dcdt.numpy()[held] if field == "conc" else solver.state.a.numpy()[held, 0])


def test_the_random_flux_and_the_random_stress_are_uncorrelated_and_pairs_independent():
    # the fluid at rest at kB T with the random flux: the solute rate and the acceleration of each
    # particle are sums of its pairs' noise. Their correlation vanishes (the stress draws xi_ij's
    # xyz, the flux its w); and the rate's variance is the sum of the pairs' variances,
    # 2 m0 C(1 - C) sum_j kappa_ij / (dt m^2) (with the pair noises of one particle correlated it
    # would be (sum_j kappa_ij^(1/2))^2 instead, 5 to 10 times more); the stress's likewise,
    # 2 kB T sum_j gamma_ij / (dt m^2). Bounds: 5 standard errors over n = 40 x 256 samples
    overrides = {"kT": 4.11e-21, "c0": 0.3}
    a, rate, solver, setup, dt = noise_samples(overrides)
    n = len(rate)
    for axis in range(2):
        assert abs(np.corrcoef(a[:, axis], rate)[0, 1]) < 5 / np.sqrt(n)
    m = solver.state.mass.numpy()[0]
    m0 = setup.model.term("random_flux").solute_mass
    n_particles = len(setup.particles["x"])
    spike = np.zeros(n_particles)
    spike[0] = 1.0
    kappa = spike_rate(setup, "conc", spike)
    velocity = np.zeros((n_particles, 3))
    velocity[0, 0] = 1.0
    gamma = spike_rate(setup, "v", velocity)
    assert kappa > 0 and gamma > 0
    se = 5 * np.sqrt(2 / n)
    assert abs(np.var(rate) / (2 * m0 * 0.3 * 0.7 * kappa / (dt * m ** 2)) - 1) < se
    for axis in range(2):
        assert abs(np.var(a[:, axis]) / (2 * overrides["kT"] * gamma / (dt * m ** 2)) - 1) < se


def test_bad_solute_walls_and_buoyancy_are_named_before_any_work():
    solver_args = {"walls": "dirichlet"}
    with pytest.raises(ParameterError, match="c_bottom"):
        solver_for("solute_channel", {**solver_args, "c_bottom": 1.5}, "cpu")
    scene = get_scenario("solute_channel")

    def setup_with(terms, drop=()):
        def setup(p):
            s = scene.setup(p)
            s.model = s.model.replace(terms=[t for t in s.model.terms if t.name not in drop] + terms)
            return s
        return dataclasses.replace(scene, setup=setup)

    with pytest.raises(ParameterError, match="concentration C_w = 1.2"):
        solver_for(setup_with([SoluteWalls(held=(("top", 1.2),))], drop=("solute_walls",)), {}, "cpu")
    with pytest.raises(ParameterError, match="'side': no such body"):
        solver_for(setup_with([SoluteWalls(held=(("side", 0.5),))], drop=("solute_walls",)), {}, "cpu")
    with pytest.raises(ParameterError, match="needs the term 'diffusion'"):
        solver_for(setup_with([], drop=("diffusion",)), {}, "cpu")
    with pytest.raises(ParameterError, match="'beta' = -3.*falls to -0.5 rho0"):
        solver_for(setup_with([Buoyancy(g=(0.0, -9.81, 0.0), beta=-3.0, c_ref=0.5)]), {}, "cpu")
    with pytest.raises(ParameterError, match="'c_ref' = 1.5"):
        solver_for(setup_with([Buoyancy(g=(0.0, -9.81, 0.0), beta=0.1, c_ref=1.5)]), {}, "cpu")


def test_buoyancy_holds_a_linear_background_out_and_drives_its_perturbation():
    # a stratified solution at rest (C_ref(y) its own profile) feels no buoyancy, only the float32
    # rounding of its lattice's pressure; a perturbation dC of one particle adds g beta dC to its
    # acceleration alone
    solver, p, setup = solver_for("internal_waves", {"amplitude": 1e-12}, "cpu")
    dt = setup.dt or min(setup.model.dt_limits().values())
    solver.initialise(dt)
    fluid = np.nonzero(solver.state.body.numpy() < 0)[0]  # the solver's order (cells), not the set-up's
    a0 = solver.state.a.numpy().astype(np.float64)
    g_beta = p["g"] * p["beta"]
    assert np.max(np.abs(a0[fluid, 1])) < 1e-3 * g_beta * abs(p["c_top"] - p["c_bottom"])
    middle = fluid[np.argmin(np.abs(solver.state.x.numpy()[fluid, 1] - p["width"] / 2))]
    c = solver.state.conc.numpy()
    c[middle] += 0.01
    solver.state.conc.assign(c)
    solver.initialise(dt)
    change = solver.state.a.numpy().astype(np.float64) - a0
    assert change[middle, 1] == pytest.approx(-g_beta * 0.01, rel=1e-4)
    assert np.max(np.abs(np.delete(change[fluid], np.searchsorted(fluid, middle), axis=0))) < 1e-6 * g_beta * 0.01
