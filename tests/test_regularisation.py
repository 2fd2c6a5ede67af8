"""The terms that regularise the particle distribution (particle shifting, the transport velocity,
density diffusion): what they fix on the Taylor-Green vortex, what they conserve, and what they
do next to walls and interfaces."""

import numpy as np
import pytest

from warpsph.params import ParameterError, resolve
from warpsph.run import run, solver_for
from warpsph.scenarios import get_scenario

LATTICE = {"kernel": "quintic", "h_over_dx": 1.0, "perturb": 0.0}  # quintic, h = dx, from the lattice (old default)
PLAIN = {**LATTICE, "method": "wcsph"}  # and no regulariser: plain WCSPH


def taylor_green(tmp_path, device, **overrides):
    res = run(get_scenario("taylor_green"), overrides, out_dir=str(tmp_path), device=device, quiet=True,
              log=lambda *_: None)
    return res.results


def test_taylor_green_at_re_10_decays_as_exact(tmp_path, device):
    r = taylor_green(tmp_path, device, Re=10, n_side=30, t_end=0.3, outputs=3, **PLAIN)
    # measured: amplitude within 0.13% of exp(-t/T) at 50 across; 0.5% leaves room for 30 across
    # and fails a wrong viscosity (1% off in nu is 0.3% in the amplitude at 0.3 T), time unit or mode
    assert np.all(np.abs(r["amplitude"] - 1) < 5e-3), r["amplitude"]


def test_3d_taylor_green_at_re_100_loses_energy_at_its_viscous_rate(tmp_path, device):
    # every Fourier mode of the 3D field has |k|^2 = 3 / L^2, so that until the nonlinear transfer
    # matters E(t) = E0 exp(-6 nu t); E0 = U^2 / 8 on the lattice. Measured at 16^3 with the
    # Wendland C2 kernel (support 4 dx): 0.9450 against 0.9418 at t = L / U (0.03% off at 24^3);
    # the quintic at h = dx breaks up as in 2D (0.819). A viscosity 10% off moves it by 0.6% at t = L / U
    r = taylor_green(tmp_path, device, dim=3, n_side=16, Re=100, t_end=1.0, outputs=4, kernel="wendland_c2",
                     h_over_dx=2.0, method="wcsph", perturb=0.0)
    exact = np.exp(-6 * 0.01 * r["time"])
    print(f"\n3D Taylor-Green Re = 100, 16^3: E / E0 {np.round(r['energy'] / r['energy'][0], 4)}, exact "
          f"{np.round(exact, 4)}")
    assert abs(r["energy"][0] - 0.125) < 1e-4
    assert np.all(np.abs(r["energy"] / r["energy"][0] / exact - 1) < 5e-3)


@pytest.mark.slow
def test_shifting_keeps_the_taylor_green_mode_at_re_100(tmp_path, device):
    plain = taylor_green(tmp_path / "plain", device, t_end=0.3, outputs=3, **PLAIN)
    shifted = taylor_green(tmp_path / "shifted", device, t_end=0.3, outputs=3, shifting=2.0, **LATTICE)
    print(f"\nTaylor-Green Re = 100, 50 across, amplitude / exact at t/T = {plain['time']}: plain "
          f"{np.round(plain['amplitude'], 4)}, shifting {np.round(shifted['amplitude'], 4)}")
    # measured: plain WCSPH 0.41 at 0.3 T (the particles line up along the stagnation points'
    # outflow); with shifting 0.966. The bound 5% is met with room; plain misses it eightfold
    assert plain["amplitude"][-1] < 0.6
    assert np.all(np.abs(shifted["amplitude"] - 1) < 0.05), shifted["amplitude"]


@pytest.mark.parametrize("term", [{"method": "shifting", "shifting": 1.5}, {"method": "transport", "transport": 1.0}],
                         ids=["shifting", "transport"])
def test_the_regularised_setting_holds_the_mode_within_one_percent(term, tmp_path, device):
    from warpsph.studies.taylor_green import SETTING

    r = taylor_green(tmp_path, device, t_end=0.3, outputs=6, **SETTING, **term)
    print(f"\nTaylor-Green Re = 100, 50 across, {term}: amplitude {np.round(r['amplitude'], 4)}, "
          f"L2 {np.round(r['l2_error'], 4)}")
    # the study's setting (Wendland C2, support 4.5 dx, start perturbed by 0.05 dx): measured within
    # 0.5% (shifting) and 0.4% (transport) to T; the same kernel and start without a term is 7.5%
    # low at 0.3 T. The bound is 1%; the L2 error (at most 2.4% and 3.5% in the study) is
    # bounded at 5%
    assert np.all(np.abs(r["amplitude"] - 1) < 0.01), r["amplitude"]
    assert np.all(r["l2_error"] < 0.05), r["l2_error"]


@pytest.mark.parametrize("terms", [{"shifting": 2.0}, {"method": "transport", "transport": 1.0},
                                   {"method": "transport", "transport": 1.0, "density": "continuity"},
                                   {"method": "wcsph", "density": "continuity", "delta": 0.1},
                                   {"shifting": 2.0, "density": "continuity", "delta": 0.1}],
                         ids=["shifting", "transport", "transport+continuity", "delta", "shifting+delta"])
def test_momentum_and_mass_conserved_with_each_term(terms, device):
    solver, _, setup = solver_for("taylor_green", {"n_side": 20, **LATTICE, **terms}, device)
    state = solver.state
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)

    def momentum():
        return (state.mass.numpy()[:, None] * state.v.numpy().astype(np.float64)).sum(axis=0)

    scale = (state.mass.numpy() * np.linalg.norm(state.v.numpy(), axis=1)).sum()
    mass, p0, x0 = state.mass.numpy().copy(), momentum(), state.x.numpy().copy()
    solver.advance(dt, 0, 1000)
    solver.check()
    # every pair term is antisymmetric (the shift's extra stress too): what is left is the
    # rounding of the per-particle sums, ~1e-7 relative each; the bound is 1e-6 per 1000 steps
    drift = np.linalg.norm(momentum() - p0) / scale
    assert drift < 1e-6, drift
    assert np.array_equal(np.sort(state.mass.numpy()), np.sort(mass))
    assert np.abs(state.x.numpy() - x0).max() > 0.1 * setup.model.fluid.dx  # the particles did move


def test_density_diffusion_damps_the_density_noise(device):
    def density_spread(delta):
        solver, _, setup = solver_for("box", {"n_side": 20, "v_rms": 1e-4, "density": "continuity", "delta": delta,
                                              "nu": 1e-7}, device)
        dt = min(setup.model.dt_limits().values())
        solver.initialise(dt)
        solver.advance(dt, 0, 300)
        n = solver.state.n.numpy()
        return n.std() / n.mean()

    plain, damped = density_spread(0.0), density_spread(0.1)
    print(f"\nrelative spread of n after 300 steps: delta = 0: {plain:.3e}, delta = 0.1: {damped:.3e}")
    # measured 2.6e-2 without and 9.9e-3 with delta = 0.1: the diffusion more than halves the spread;
    # a term that does not act, or acts with the wrong sign, leaves it at or above the undamped one
    assert damped < 0.5 * plain


@pytest.mark.parametrize("overrides", [pytest.param({"shifting": 2.0}, id="shifting", marks=pytest.mark.slow),
                                       pytest.param({"density": "continuity", "delta": 0.1}, id="delta")])
def test_poiseuille_startup_keeps_its_bounds_with_the_term_next_to_walls(overrides, tmp_path, device):
    res = run(get_scenario("poiseuille"), overrides, out_dir=str(tmp_path), device=device, quiet=True,
              log=lambda *_: None)
    e = res.results["l2_error"]
    # the bounds (2% at each time, 0.75% at steady state); measured 3.6e-4 ... 9.4e-5 with
    # either term, as without: next to the filled wall the shift and the diffusion have nothing to do
    assert np.all(e < 0.02) and e[-1] < 0.0075, e


@pytest.mark.slow
def test_shifting_does_not_carry_particles_across_an_interface(device):
    from scipy.spatial import cKDTree

    def run_slab(shifting):
        solver, p, setup = solver_for("slab", {"shifting": shifting}, device)
        s, dx = solver.state, p["dx"]
        height, length = p["n_y"] * dx, p["n_x"] * dx
        x = s.x.numpy()
        x[:, :2] += np.random.default_rng(3).uniform(-0.2, 0.2, (len(x), 2)) * dx
        x[:, 0] %= length
        x[:, 1] %= height
        s.x.assign(x)
        solver.build_neighbours(sort=True)
        dt = min(setup.model.dt_limits().values())
        solver.initialise(dt)
        solver.advance(dt, 0, 1000)
        x, a = s.x.numpy(), s.phase.numpy() == 0
        depth = height / 4 - np.abs(x[:, 1] - height / 2)  # > 0 inside fluid a's band
        crossed = int(np.sum(depth[a] < -0.5 * dx) + np.sum(depth[~a] > 0.5 * dx))
        closest = cKDTree(x[:, :2], boxsize=(length, height)).query(x[:, :2], 2)[0][:, 1].min() / dx
        return crossed, closest

    (crossed_plain, closest_plain), (crossed, closest) = run_slab(0.0), run_slab(2.0)
    print(f"\nslab from a lattice disturbed by 0.2 dx, 1000 steps: crossed {crossed_plain} / {crossed}, "
          f"closest pair {closest_plain:.3f} / {closest:.3f} dx (without / with shifting)")
    # measured: none crosses either way; the closest pair 0.29 dx without shifting, 0.37 dx with it
    assert crossed == 0
    assert closest > closest_plain


@pytest.mark.parametrize("scenario,overrides,message", [
    ("thermal_box", {"shifting": 2.0}, "kT > 0"),
    ("thermal_box", {"density": "continuity", "delta": 0.1}, "kT > 0"),
    ("box", {"delta": 0.1}, "density = continuity"),
    ("cylinder_array", {"shifting": 2.0}, "'transport' = 0"),
    ("drop", {"density": "continuity", "delta": 0.1}, "Laplace pressure jump"),
])
def test_terms_that_cannot_act_refuse_before_any_work(scenario, overrides, message):
    sc = get_scenario(scenario)
    with pytest.raises(ParameterError, match=message):
        sc.setup(resolve(sc.params, overrides))


def test_the_transport_velocity_refuses_two_fluids():
    from warpsph.terms.transport_velocity import TransportVelocity

    sc = get_scenario("slab")
    model = sc.setup(resolve(sc.params, {})).model
    with pytest.raises(ParameterError, match="fluid-fluid interface"):
        model.replace(terms=model.terms + (TransportVelocity(p_background=1.0),))


def test_the_vortex_lattice_is_unstable_at_re_1000_to_the_box_shear_modes():
    from warpsph.analytic import shear_amplitude, taylor_green_seeded

    x = np.random.default_rng(0).uniform(0.0, 1.0, (20000, 2))
    v = np.c_[0.3 * np.sin(2 * np.pi * x[:, 1] + 0.7), 0.4 * np.cos(2 * np.pi * x[:, 0])]
    # the projection is a Monte Carlo quadrature over 20,000 random points: its error is about
    # 0.35 / sqrt(20000) = 0.0025, so 0.01 is four of them
    assert abs(shear_amplitude(x, v) - np.sqrt((0.3 ** 2 + 0.4 ** 2) / 2)) < 0.01
    # the unseeded vortex is an exact solution: it decays as exp(-t / T) to rounding
    exact = taylor_green_seeded(1000.0, 0.0, [1.0], n=32)
    assert abs(exact["amplitude"][-1] - 1) < 1e-9 and exact["shear"][-1] < 1e-12
    # seeded shear modes decay viscously at Re = 100 (exp(t / 2T) relative to the vortex, 1.65 at T;
    # measured 2.3) and grow 215-fold (32^2; 258 at 64^2) at Re = 1000, taking the vortex's energy
    stable, unstable = (taylor_green_seeded(Re, 1e-4, [1.0], n=32) for Re in (100.0, 1000.0))
    assert stable["shear"][-1] < 3e-4 and abs(stable["amplitude"][-1] - 1) < 1e-6
    assert unstable["shear"][-1] > 1e-2 and unstable["amplitude"][-1] < 1 - 1e-4
