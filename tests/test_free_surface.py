"""A liquid with a free surface: its pairwise strengths against the pairs' energies and Young's law
in vacuum (the scene's physics: test_defaults runs the default free slab, mechanical equilibrium
with vacuum and the bulk at n0; the study free-surface-tension measures the tension factor)."""

import math

import numpy as np
import pytest

from warpsph.pairwise_parameters import interfacial_tension
from warpsph.scenarios.free_surface import free_surface_strengths


@pytest.mark.parametrize("theta0, factor", [(30.0, 1.0), (90.0, 1.79), (150.0, 1.79)])
def test_the_pairs_energy_is_sigma_over_the_tension_factor_and_youngs_law_holds_against_vacuum(theta0, factor):
    """With a phase of no strength for vacuum, in the pairs' energies: sigma_a,vacuum = T_aa = sigma /
    tension_factor, and sigma_sv - sigma_sl = 0 - sigma_sl = T_aa cos(theta0) (the solid has no
    cohesion of its own)."""
    n, h_int, sigma = 1e10, 4.5e-5, 1e-5
    f = free_surface_strengths(sigma=sigma, theta0_deg=theta0, n=n, n_solid=n, h_int=h_int, dim=2, shape="gaussian",
                               tension_factor=factor)
    (s_aa, s_as), (_, s_ss) = f.s
    s = np.array([[s_aa, 0.0, s_as], [0.0, 0.0, 0.0], [s_as, 0.0, s_ss]])  # liquid, vacuum, solid
    tension = interfacial_tension(s, np.full(3, n), h_int, 2, shape="gaussian")
    assert tension[0, 1] == pytest.approx(sigma / factor, rel=1e-6)
    assert -tension[0, 2] == pytest.approx(sigma / factor * math.cos(math.radians(theta0)), abs=1e-6 * sigma)
