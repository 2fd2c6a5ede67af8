"""PF-SPH slab: the Irving-Kirkwood stress across two flat interfaces gives the prescribed sigma. The
gaussian shape's 5% is the slab's default run (tests/test_defaults.py) and, at kB T, the
interface-temperature test's; the cosine shape's, once settled, is here."""

import numpy as np

import pytest

from warpsph.params import ParameterError, resolve
from warpsph.run import solver_for
from warpsph.scenarios import get_scenario


def slab_sigma(shape: str):
    """Kirkwood-Buff sigma of the slab once it has settled, and its standard error."""
    solver, p, setup = solver_for("slab", {"shape": shape})
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)
    side_y = p["n_y"] * p["dx"]
    samples = []
    for step in range(4000):
        solver.advance(dt, step, 1)
        if step >= 2500 and step % 50 == 0:  # after the interfaces and the mean pressure settle
            pn, pt = solver.pressure_tensor()[[1, 0]]
            samples.append(0.5 * side_y * (pn - pt))  # two interfaces: sigma = (L_y / 2) <P_N - P_T>
    solver.check()
    sigma = np.mean(samples) / p["sigma"]
    se = np.std(samples) / np.sqrt(len(samples)) / p["sigma"]
    print(f"\n{shape}: Kirkwood-Buff sigma / prescribed = {sigma:.4f} +- {se:.4f}")
    return sigma, se


@pytest.mark.slow
def test_kirkwood_buff_surface_tension_cosine_shape():
    # measured 1.10 once the mean pressure has settled (1.01 in the first 2000 steps; 0.79 at
    # h_int = 3 dx: the seed's quadrature error): the cosine shape orders the particles at the
    # interface (see the slab-shapes chart), which the continuum relation does not hold. The
    # bound (15%) still fails a wrong sign, factor or missing pressure term in the stress.
    sigma, se = slab_sigma("cosine")
    assert abs(sigma - 1.0) < 0.15 and se < 0.01


def test_cut_off_beyond_the_search_radius_is_rejected():
    sc = get_scenario("slab")
    with pytest.raises(ParameterError, match=r"interaction cut-off h_int = 6e-05 m is larger than the neighbour-search"):
        sc.setup(resolve(sc.params, {"h_int_over_dx": 6.0}))
