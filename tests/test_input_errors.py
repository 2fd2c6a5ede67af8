"""Bad input stops before any work with a message naming the parameter, value and what is allowed;
an unstable run stops naming the step, the particle and the criterion, and keeps its checkpoint."""

import os

import numpy as np
import pytest

from warpsph.cli import main
from warpsph.io import read_checkpoint
from warpsph.params import ParameterError
from warpsph.run import run
from warpsph.scenario import Scenario
from warpsph.scenarios import get_scenario
from warpsph.scenarios.channel import POISEUILLE, poiseuille_setup
from warpsph.run import solver_for
from warpsph.solver import InstabilityError
from warpsph.studies.relax import relax


def run_poiseuille(tmp_path, **overrides):
    return run(POISEUILLE, overrides, out_dir=str(tmp_path), device="cpu", quiet=True, log=lambda *_: None)


@pytest.mark.parametrize("overrides, message", [
    ({"bogus": "1"}, r"unknown parameter 'bogus'; allowed: .*width"),
    ({"width": "-1e-3"}, r"parameter 'width' = -0.001 \[m\] is not allowed: must be > 0"),
    ({"n_across": "0"}, r"parameter 'n_across' = 0 is not allowed: must be >= 4"),
    ({"nu": "0"}, r"parameter 'nu' = 0.0 \[m\^2/s\] is not allowed: must be > 0"),
    ({"h_over_dx": "5"}, r"parameter 'h_over_dx' = 5.0 is not allowed: must be >= 0.8 and <= 3"),
    ({"kernel": "cubic"}, r"parameter 'kernel' = 'cubic' is not allowed: must be one of quintic, wendland_c2"),
    ({"n_across": "ten"}, r"parameter 'n_across': cannot read 'ten' as int"),
    ({"dt": "1e-3"}, r"parameter 'dt' = 0.001 s is above the viscous stability limit 7.8\d*e-05 s"),
    ({"n_across": 20.5}, r"parameter 'n_across' = 20.5 is not allowed: must be a whole number"),
    ({"kernel": 3}, r"parameter 'kernel' = 3 is not allowed: must be a str, like the default 'quintic'"),
])
def test_bad_parameter_is_named(tmp_path, overrides, message):
    with pytest.raises(ParameterError, match=message):
        run_poiseuille(tmp_path, **overrides)
    assert not os.listdir(tmp_path)  # stopped before any work


def test_domain_too_small_for_support(tmp_path):
    with pytest.raises(ValueError, match=r"periodic length along axis x is 0.005 m; it must be at least 2 search radii"):
        run(get_scenario("box"), {"n_side": "5"}, out_dir=str(tmp_path), device="cpu", quiet=True, log=lambda *_: None)
    assert not os.listdir(tmp_path)


def test_study_runs_shorter_than_their_samples_are_rejected():
    with pytest.raises(ValueError, match=r"steps = 20: a run of 50 samples needs at least 50 steps"):
        relax("drop", {}, "cpu", 20, 50, lambda solver, p: 0.0)


def test_unknown_scenario_on_the_command_line(capsys):
    assert main(["run", "nonesuch"]) == 2
    assert "unknown scenario 'nonesuch'; available: box, " in capsys.readouterr().err


def test_unstable_run_names_step_particle_and_criterion(tmp_path):
    # one fluid particle (the first, nearest the wall) shot at the wall far faster than any
    # stability limit allows: it passes through the wall layers and out of the box (y is not
    # periodic); its neighbours are dragged along, later in the kernel's order
    shot = []

    def setup(p):
        s = poiseuille_setup(p)
        first = int(np.argmin(np.where(s.particles["body"] < 0, s.particles["x"][:, 1], np.inf)))
        s.particles["v"][first, 1] = -50.0
        shot.append(first)  # its id: ids are the set-up's order
        return s

    bad = Scenario("leak", "a particle leaves the channel", POISEUILLE.params, setup)
    with pytest.raises(InstabilityError, match=r"unstable at step \d+: particle (\d+): a particle left the domain "
                                               r"along a non-periodic axis; last good checkpoint: .*leak.checkpoint.h5") as err:
        run(bad, {"n_across": 20}, out_dir=str(tmp_path), device="cpu", quiet=True, checkpoint_every=1,
            log=lambda *_: None)
    assert f"particle {shot[0]}:" in str(err.value)
    arrays, step, _, _ = read_checkpoint(str(tmp_path / "leak.checkpoint.h5"))
    assert step == 0 and np.all(np.abs(arrays["x"][:, 1]) < 2e-3)  # the initial, good state
    assert not (tmp_path / "leak.h5").exists() and (tmp_path / "leak.h5.part").exists()


def test_non_finite_initial_state_is_rejected(tmp_path):
    def setup(p):
        s = poiseuille_setup(p)
        s.particles["v"][7, 0] = np.nan
        return s

    bad = Scenario("nan", "a NaN velocity", POISEUILLE.params, setup)
    with pytest.raises(ParameterError, match=r"initial state: particle 7 has a non-finite v"):
        run(bad, {"n_across": 20}, out_dir=str(tmp_path), device="cpu", quiet=True, log=lambda *_: None)
    assert not os.listdir(tmp_path)


def test_a_particle_past_half_the_skin_is_caught(device):
    # one particle of a periodic box sent three half skins in one step, the list not rebuilt in it:
    # its neighbours may be missing from the lists, and the drift's test (farther_than) says so
    solver, _, setup = solver_for("box", {"dim": 2, "n_side": 16, "v_rms": 0.0}, device)
    state = solver.state
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)
    solver.advance(dt, 0, 1)
    solver.check()  # the step at rest is good
    v = state.v.numpy()
    v[state.pid.numpy() == 7, 0] = 3.0 * solver.constants.half_skin / dt
    state.v.assign(v)
    solver.advance(dt, 1, 1)
    with pytest.raises(InstabilityError, match=r"unstable at step 1: particle 7: a particle moved more than half "
                                               r"the Verlet skin between list builds"):
        solver.check()


def test_nan_during_a_run_is_caught(device):
    solver, _, _ = solver_for("poiseuille", {"n_across": 20}, device)
    state = solver.state
    solver.initialise(1e-5)
    solver.advance(1e-5, 0, 1)
    a = state.a.numpy()
    a[state.pid.numpy() == 7, 0] = np.inf  # as an overflowing force would leave it
    state.a.assign(a)
    solver.advance(1e-5, 1, 1)
    with pytest.raises(InstabilityError, match=r"unstable at step 1: particle 7: a position, velocity or "
                                               r"acceleration is not finite"):
        solver.check()
