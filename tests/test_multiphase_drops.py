"""PF-SPH drops (issue 5): the relaxation's wall-clock limit, bad input. The full studies (R/dx 10-30,
five angles, 3D, density ratios, slipping walls) are ``warpsph validate young-laplace | contact-angles |
contact-angles-r12 | contact-angles-slip``."""

import pytest

from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario
from warpsph.studies.multiphase import drop_laplace, drop_overrides
from warpsph.studies.relax import relax


# (the thermal drop spreading to 60 on Navier walls of slip length 2 dx, 4000 steps, was here too: the
# contact-angles-slip study keeps it; the wall_drop default's run (tests/test_defaults.py) holds the
# thermal angle at 60 on no-slip walls; CI's time limit took it out of the tests)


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

