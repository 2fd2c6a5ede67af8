"""PF-SPH drops (issue 5): static contact angle from both sides with thermal motion, density ratio,
bad input. The full studies (R/dx 10-30, five angles, 3D) are ``warpsph validate young-laplace |
contact-angles``."""

import pytest

from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario
from warpsph.studies_json import depinning_kT, drop_laplace, drop_overrides, laplace_summary, relax, wall_angle


def settled_angle(start: str) -> float:
    """Contact angle [degrees] of a theta0 = 60 drop (R = 12 dx) relaxed from ``start`` with the
    random stress that frees the contact line, mean of the last fifth."""
    over = {"shape": "gaussian", "theta0": 60.0, "n_x": 64, "n_y": 28, "drop_radius": 1.2e-4, "start": start,
            "seed": 1}
    over["kT"] = depinning_kT(over, 0.1)
    run = relax("wall_drop", over, "cpu", 6000, 30, wall_angle)
    assert not run["failure"], run["failure"]
    return sum(run["values"][-6:]) / 6


def test_thermal_contact_line_settles_to_one_angle_from_both_sides():
    # Without thermal motion the particle wall pins the contact line: at theta0 = 60 a receding film
    # stops at 53.3 and a spreading block at 71.8 degrees, 18 apart. At a thermal speed of 0.1 the
    # capillary speed both settle to one angle (measured 67.7 and 70.5 in this box; 68.4 and 67.5
    # at R = 20 dx): they must agree within 5 degrees, and lie on the wetting side of 90 (a wrong
    # sign of cos(theta0) in s_sa - s_sb puts them near 120). The angle itself, 8 degrees above
    # theta0 at R = 12 and 20 dx, is the model's deviation from Young's law (README, contact angles).
    film, block = settled_angle("film"), settled_angle("block")
    print(f"\ntheta0 = 60 with thermal motion: from a film {film:.1f}, from a block {block:.1f}")
    assert abs(film - block) < 5.0
    assert 45.0 < min(film, block) and max(film, block) < 85.0


def test_drop_with_a_ten_times_lighter_outer_fluid_holds_the_laplace_jump():
    # density ratio 1:10 (fluid b ten times lighter, its sound speed sqrt(10) higher, the time step
    # smaller): the drop stays stable and its pressure jump stays within 25% of sigma / R after
    # 4000 steps (measured 0.84: the drop still rings and creeps; the converged slope is in the young-laplace study)
    run = relax("drop", drop_overrides(10, density_ratio=0.1), "cpu", 4000, 10, drop_laplace)
    assert not run["failure"], run["failure"]
    ratio = laplace_summary(run, 1e-5)["ratio"]
    print(f"\ndensity ratio 0.1, R = 10 dx: dp R / sigma = {ratio:.3f}")
    assert abs(ratio - 1.0) < 0.25


@pytest.mark.parametrize("name, overrides, message", [
    ("wall_drop", {"theta0": "180"}, r"theta0"),
    ("wall_drop", {"theta0": "0"}, r"theta0"),
    ("drop", {"sigma": "-1e-5"}, r"sigma"),
    ("drop", {"density_ratio": "0"}, r"density_ratio"),
    ("wall_drop", {"start": "sphere"}, r"start"),
])
def test_bad_drop_parameters(name, overrides, message):
    with pytest.raises(ParameterError, match=message):
        resolve(get_scenario(name).params, overrides)
