"""PF-SPH drops (issue 5): static contact angle from both sides, density ratio, bad input. The full
studies (R/dx 10-30, five angles, 3D) are ``warpsph validate young-laplace | contact-angles``."""

import pytest

from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario
from warpsph.studies_json import drop_laplace, drop_overrides, laplace_summary, relax, wall_angle


def settled_angle(start: str) -> float:
    """Contact angle [degrees] of a theta0 = 60 drop (R = 12 dx) relaxed from ``start``, mean of the last fifth."""
    run = relax("wall_drop", {"shape": "gaussian", "theta0": 60.0, "n_x": 64, "n_y": 28, "drop_radius": 1.2e-4,
                              "start": start}, "cpu", 6000, 30, wall_angle)
    assert not run["failure"], run["failure"]
    return sum(run["values"][-6:]) / 6


def test_contact_angle_is_bracketed_by_spreading_and_receding():
    # measured: receding from a film 53.3, spreading from a block 71.8 degrees (the particle wall pins
    # the contact line); theta0 = 60 must lie between them and the midpoint within the 5 degrees.
    # A wrong sign of cos(theta0) in s_sa - s_sb would put both above 90.
    receding, spreading = settled_angle("film"), settled_angle("block")
    print(f"\ntheta0 = 60: receding {receding:.1f}, spreading {spreading:.1f}, midpoint {(receding + spreading) / 2:.1f}")
    assert receding < 60.0 < spreading
    assert abs(0.5 * (receding + spreading) - 60.0) < 5.0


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
