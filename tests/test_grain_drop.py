"""A drop on a curved solid: the angle of two circles on the lattice, and the scene's refusals."""

import math

import numpy as np
import pytest

from warpsph.geometry import lattice
from warpsph.grain_angle import grain_contact_angle
from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario


@pytest.mark.parametrize("theta", [60.0, 90.0, 120.0, 150.0])
def test_the_angle_of_a_lattice_cap_on_a_disc_is_read_within_2_degrees(theta):
    # a disc of R_d = 12 dx whose circle meets a grain of R_c = 36 dx at theta inside it, its lattice
    # points: read 61.4, 90.1, 119.3, 148.9 by the geometric circle fit on the arc left above the
    # excluded layer of 4.5 dx (Kasa's algebraic fit, biased on a short arc, reads 63.6 at 60). At 30
    # degrees the whole cap lies within that layer. The bound, 2 degrees: the lattice's staircase
    # leaves up to 1.4 here, and a fit with the Kasa bias (3.6 at 60) or a wrong sign in the
    # triangle's cosine (the angle in fluid b) fails at 60, 120 and 150
    dx, r_d, r_c, side = 1.0, 12.0, 36.0, 120.0
    x = lattice([120, 120], dx, (0.0, 0.0, 0.0))[:, :2]
    centre = np.array([side / 2, side / 2 - r_d])
    d = math.sqrt(r_d ** 2 + r_c ** 2 - 2 * r_d * r_c * math.cos(math.radians(theta)))
    to_grain = np.linalg.norm(x - centre, axis=1)
    drop = np.linalg.norm(x - centre - (0.0, d), axis=1) < r_d
    phase = np.where(to_grain < r_c, 2, np.where(drop, 0, 1))
    measured = grain_contact_angle(x, phase, 0, 1, dx, centre, r_c, 4.5 * dx)
    print(f"\ntheta {theta:g}: read {measured:.2f}")
    assert abs(measured - theta) < 2.0


def test_a_box_too_small_for_the_grain_and_the_drop_is_refused():
    sc = get_scenario("grain_drop")
    with pytest.raises(ParameterError, match=r"parameter 'n_x' = 50 is not allowed: the grain and the drop"):
        sc.setup(resolve(sc.params, {"n_x": 50}))
