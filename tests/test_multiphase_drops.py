"""PF-SPH drops (issue 5): the static contact angle with thermal motion on slipping walls, the
relaxation's wall-clock limit, bad input. The full studies (R/dx 10-30, five angles, 3D, density ratios) are
``warpsph validate young-laplace | contact-angles | contact-angles-r12``."""

import pytest

from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario
from warpsph.studies.multiphase import depinning_kT, drop_laplace, drop_overrides, wall_angle
from warpsph.studies.relax import relax


def settled_angle(theta0: float, start: str, slip_length: float = 0.0, steps: int = 6000) -> float:
    """Contact angle [degrees] of a drop (R = 12 dx) relaxed from ``start`` with the random stress
    that frees the contact line for ``steps`` steps, sampled every 200, mean of the last three
    fifths (after the overshoot); the walls' Navier slip length [m]."""
    over = {"shape": "gaussian", "theta0": theta0, "n_x": 64, "n_y": 28, "drop_radius": 1.2e-4, "start": start,
            "seed": 1, "slip_length": slip_length}
    over["kT"] = depinning_kT(over, 0.1)
    run = relax("wall_drop", over, "cpu", steps, steps // 200, wall_angle)
    assert not run["failure"], run["failure"]
    last = run["values"][-(3 * steps // 1000):]
    return sum(last) / len(last)


@pytest.mark.slow
# (beading up to 120 on no-slip walls, 6000 steps, was here too: the contact-angles-r12 study
# keeps it, 121.4 on the CPU, with 30, 60, 90 and 150; CI's time limit took it out of the tests)
@pytest.mark.parametrize("theta0, slip_length, steps", [(60.0, 2e-5, 4000)], ids=["60-navier-slip-2dx"])
def test_thermal_drop_settles_to_youngs_angle(theta0, slip_length, steps):
    # A block (theta = 90 at the start) spreads to theta0 = 60 or beads up to 120: Young's law on
    # both sides of 90, with the contact line moving outward and inward. The spreading block at 60
    # on no-slip walls is the wall_drop scenario's default run (R = 12 dx, 72 across, 4000 steps),
    # which tests/test_defaults.py runs against the same bound. Beading up to 120 the angle
    # overshoots to 125-127 by step 2400, then wanders with the noise over thousands of steps
    # (seed 1: 119.9 at 3600, 125.6 at 6000, 117.4 at 8200), so the mean is taken from step 2600:
    # 123.5, 121.4 and 123.0 with seeds 1, 0 and 2 (over steps 2600-9000: 121.7, 120.5, 121.3; over
    # the last fifth only, 124.5, 121.7, 123.2). On the slip walls the line slides to 57 by step 2000
    # and stays within 54.3 ... 59.4 after, so 4000 steps (the wall_drop default's) settle it.
    # Without thermal motion the particle wall pins the line (at 60 a receding film stopped at
    # 53.3, a spreading block at 71.8); a thermal speed of 0.1 the capillary speed frees it. The
    # circle fit reads ideal lattice caps of this size within 1.5; the tolerance is 5. With the wall's
    # pressure mirrored from each fluid particle (no tangential pressure gradient next to the
    # wall) the block gave 70.5 at 60. On Navier walls of slip length 2 dx (the contact line
    # slides; warpsph.terms.navier_slip, with its noise) the same holds; without thermal motion a
    # block spreads there to 65.3 (66.0 with no slip, 63.4 with free slip).
    theta = settled_angle(theta0, "block", slip_length, steps)
    print(f"\ntheta0 = {theta0:g} with thermal motion, from a block, slip length {slip_length:g} m: {theta:.1f}")
    assert abs(theta - theta0) < 5.0


# (the drop in a ten times lighter outer fluid, 4000 steps, was here too: the young-laplace study
# keeps density ratio 0.1, bench.agreement its run; CI's time limit took it out of the tests)


@pytest.mark.parametrize("name, overrides, message", [
    ("wall_drop", {"theta0": "180"}, r"theta0"),
    ("wall_drop", {"theta0": "0"}, r"theta0"),
    ("drop", {"sigma": "-1e-5"}, r"sigma"),
    ("drop", {"density_ratio": "0"}, r"density_ratio"),
    ("wall_drop", {"start": "sphere"}, r"start"),
    ("wall_drop", {"sigma": "0"}, r"parameter 'sigma' = 0.0 \[N/m \(3D\), N \(2D\)\] is not allowed: must be > 0"),
])
def test_bad_drop_parameters(name, overrides, message):
    with pytest.raises(ParameterError, match=message):
        resolve(get_scenario(name).params, overrides)


def test_relaxation_stops_at_its_wall_clock_limit():
    # a study run over its time budget keeps the samples it took and says why it stopped
    run = relax("drop", drop_overrides(10), "cpu", 10**5, 10**4, drop_laplace, max_wall_s=1.0)
    assert 0 < len(run["values"]) < 10**4
    assert run["failure"].startswith("stopped at the wall-clock limit of 1 s after")
    assert run["steps"][-1] == 10 * len(run["values"])

