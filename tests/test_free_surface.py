"""A liquid with a free surface: its pairwise strengths against Young's law in vacuum, and the
continuity equation's number density up to the surface (the scene's physics: test_defaults runs
the default free slab, mechanical equilibrium with vacuum)."""

import math

import numpy as np
import pytest

from warpsph.pairwise_parameters import interfacial_tension
from warpsph.params import resolve
from warpsph.scenarios.free_surface import PARAMS, free_slab_setup, free_surface_strengths
from warpsph.solver import Solver
from warpsph.state import State
from warpsph.terms.continuity import Continuity


@pytest.mark.parametrize("theta0", [30.0, 90.0, 150.0])
def test_the_liquids_tension_is_its_own_energy_and_youngs_law_holds_against_vacuum(theta0):
    """With a phase of no strength for vacuum: sigma_a,vacuum = T_aa = sigma, and sigma_sv - sigma_sl =
    0 - sigma_sl = sigma cos(theta0) (the solid has no cohesion of its own)."""
    n, h_int, sigma = 1e10, 4.5e-5, 1e-5
    f = free_surface_strengths(sigma=sigma, theta0_deg=theta0, n=n, n_solid=n, h_int=h_int, dim=2, shape="gaussian")
    (s_aa, s_as), (_, s_ss) = f.s
    s = np.array([[s_aa, 0.0, s_as], [0.0, 0.0, 0.0], [s_as, 0.0, s_ss]])  # liquid, vacuum, solid
    tension = interfacial_tension(s, np.full(3, n), h_int, 2, shape="gaussian")
    assert tension[0, 1] == pytest.approx(sigma, rel=1e-6)
    assert -tension[0, 2] == pytest.approx(sigma * math.cos(math.radians(theta0)), abs=1e-6 * sigma)


def surface_and_bulk_n(summed: bool) -> tuple:
    """n / n0 of the slab's outermost rows and of its middle at the forces of t = 0, with the
    scene's free_continuity or (``summed``) the continuity equation summed at every list build."""
    p = resolve(PARAMS, {})
    setup = free_slab_setup(p)
    model = setup.model
    if summed:
        model = model.replace(terms=[Continuity() if t.name == "free_continuity" else t for t in model.terms])
    solver = Solver(model=model, state=State.from_numpy(model.fields, setup.particles, "cpu"), domain=setup.domain,
                    device="cpu")
    solver.calibrate(solver.lattice_calibration())
    solver.initialise(min(model.dt_limits().values()))
    y, n = solver.state.x.numpy()[:, 1], solver.state.n.numpy() * p["dx"] ** 2
    return n[(y < y.min() + 0.5 * p["dx"]) | (y > y.max() - 0.5 * p["dx"])], n[np.abs(y - np.median(y)) < p["dx"]]


def test_a_free_surface_keeps_the_bulks_number_density_where_a_summation_would_halve_it():
    surface, bulk = surface_and_bulk_n(summed=False)
    assert np.allclose(surface, bulk[0], rtol=1e-6) and np.allclose(bulk, 1.0, atol=1e-3)
    surface, bulk = surface_and_bulk_n(summed=True)
    assert np.all(surface < 0.7) and np.allclose(bulk, 1.0, atol=1e-3)
