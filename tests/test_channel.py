"""Start-up Poiseuille and Couette flow against the Morris, Fox and Zhu (1997) series."""

import numpy as np
import pytest

from warpsph.run import run
from warpsph.scenarios import get_scenario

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
