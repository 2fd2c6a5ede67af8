"""Start-up Poiseuille and Couette flow against the Morris, Fox and Zhu (1997) series; two layers of
different viscosity against the layered start-up, and at kB T at the walls and the interface."""

import numpy as np
import pytest

from warpsph.analytic import couette_startup, layered_startup, layered_steady, poiseuille_startup, relative_l2
from warpsph.model import Fluid, Model, Phase
from warpsph.params import ParameterError
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.terms.viscosity import Viscosity

TIMES = (0.0225, 0.1125, 0.225, 1.0)


def errors(name, tmp_path, device, **overrides):
    res = run(get_scenario(name), overrides, out_dir=str(tmp_path), device=device, quiet=True, log=lambda *_: None)
    assert np.allclose(res.results["time"], [t for t in overrides.get("t_out", TIMES)])
    return res.results["l2_error"]


@pytest.mark.parametrize("name", ["poiseuille", "couette"])
def test_startup_flow_matches_morris_series_at_40_across(name, tmp_path, device):
    e = errors(name, tmp_path, device)
    print(f"\n{name} 40 across, relative L2 error at t = {TIMES}: {np.array2string(e, precision=2)}")
    # the bounds: 2% at each time, 0.75% at steady state (PySPH: 0.77%)
    assert np.all(e < 0.02) and e[-1] < 0.0075
    # what this code reaches (measured 3.6e-4, 2.0e-4, 9.6e-5, 9.0e-5 for Poiseuille and
    # 7.7e-4, 3.6e-5, 3.6e-5, 3.0e-5 for Couette): a tenfold margin still fails a wrong viscous
    # term, wall treatment or time step, each of which costs more than 1e-3
    assert np.all(e < 5e-3) and e[-1] < 1e-3


def test_poiseuille_error_falls_with_resolution(tmp_path, device):
    # at t = 0.0225 s the profile's boundary layers are steepest; fixed h/dx, so the seed's
    # integral error C1 h^2 dominates: order 2 expected (measured 2.0 for 20 -> 40 -> 80)
    t = (0.0225,)
    e20 = errors("poiseuille", tmp_path / "20", device, n_across=20, t_out=t)[0]
    e40 = errors("poiseuille", tmp_path / "40", device, n_across=40, t_out=t)[0]
    order = np.log2(e20 / e40)
    print(f"\nPoiseuille at t = 0.0225 s: L2 error {e20:.3e} (20 across), {e40:.3e} (40 across), order {order:.2f}")
    assert 1.6 < order < 2.6


def test_poiseuille_3d_matches_series(tmp_path, device):
    e = errors("poiseuille", tmp_path, device, dim=3, n_across=10, t_out=(0.225, 1.0))
    print(f"\nPoiseuille 3D, 10 across, L2 error at t = 0.225, 1 s: {e}")
    # coarse: 10 across; in 2D the same resolution gives 5e-3 and 3e-4
    assert np.all(e < 0.01)


def test_the_layered_reference_is_exact_where_it_has_closed_forms():
    # the finite-volume start-up (the interface on a face, its kink kept): at t = inf the closed-form
    # two-layer profiles, whose u and mu du/dy are continuous at L/2; at one viscosity Morris's series
    L, y = 1e-3, np.linspace(0.0, 1e-3, 201)
    for ratio in (1.0, 10.0, 100.0):
        for force, speed in ((2e-4, 0.0), (0.0, 2.5e-5)):
            nus = {"force": force, "wall_speed": speed, "nu_a": 1e-6, "nu_b": ratio * 1e-6, "width": L}
            steady = layered_steady(y, **nus)
            assert relative_l2(layered_startup(y, np.inf, **nus), steady) < 1e-10
            d = 1e-8 * L
            below, middle, above = layered_steady(np.array([L / 2 - d, L / 2, L / 2 + d]), **nus)
            stress_a, stress_b = 1e-6 * (middle - below) / d, ratio * 1e-6 * (above - middle) / d
            scale = force * L + 1e-6 * speed / L  # the walls' shear stress / rho at one viscosity [m^2/s^2]
            assert abs(stress_a - stress_b) < 1e-6 * scale and abs(above - below) < 1e-6 * abs(middle)
    for t in TIMES[:3]:
        one = {"nu_a": 1e-6, "nu_b": 1e-6, "width": L}
        assert relative_l2(layered_startup(y, t, force=2e-4, wall_speed=0.0, **one),
                           poiseuille_startup(y, t, force=2e-4, nu=1e-6, width=L)) < 1e-5
        assert relative_l2(layered_startup(y, t, force=0.0, wall_speed=2.5e-5, **one),
                           couette_startup(y, t, wall_speed=2.5e-5, nu=1e-6, width=L)) < 1e-5


@pytest.mark.slow
@pytest.mark.parametrize("name", ["poiseuille", "couette"])
def test_two_layers_of_viscosity_ratio_10_match_the_layered_startup_at_20_across(name, tmp_path, device):
    # mu_b / mu_a = 10 (the upper half): measured 4.3e-3, 3.6e-3, 4.0e-3, 4.0e-3 (Poiseuille) and
    # 3.1e-3, 7.8e-4, 1.0e-3, 1.1e-3 (Couette); the scenario's bounds: 2% at each time, 0.75% at the
    # steady state. With the mean of the two viscosities at a-b pairs instead of the harmonic mean
    # the interface carries fluid b's stress into fluid a
    e = errors(name, tmp_path, device, viscosity_ratio=10.0, n_across=20)
    print(f"\n{name}, two layers mu_b / mu_a = 10, 20 across: {np.array2string(e, precision=2)}")
    assert np.all(e < 0.02) and e[-1] < 0.0075


@pytest.mark.slow
def test_two_layers_at_kT_are_at_kT_at_the_walls_and_the_interface(tmp_path, device):
    # mu_b / mu_a = 10 at rest: each of 3 layers at each wall and on each side of the interface, and the
    # bulk, within 3% of kB T (measured: largest deviation 0.023, standard errors up to 0.017; 25 steps a
    # frame, the fluid a's velocities decorrelating 10 times slower per step at the viscous step of b)
    res = run(get_scenario("thermal_channel"), {"viscosity_ratio": 10.0, "steps_per_frame": 25}, out_dir=str(tmp_path),
              device=device, quiet=True, log=lambda *_: None)
    assert "interface_a_temperature" in res.results and res.checks[0].passed, res.checks


def test_a_phase_viscosity_that_is_not_positive_is_refused():
    fluid = Fluid(dim=2, kernel="quintic", h=1.5e-5, dx=1e-5, rho0=1e3, sound_speed=1.0, v_max=0.1,
                  phases=(Phase("a"), Phase("b", nu=-1e-6)))
    with pytest.raises(ParameterError, match=r"viscosity of phase 'b': nu = -1e-06 m\^2/s is not allowed"):
        Model(fluid=fluid, terms=[Viscosity(nu=1e-6)])
