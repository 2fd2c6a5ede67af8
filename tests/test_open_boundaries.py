"""Open boundaries (warpsph.terms.open_boundaries): a run with an inlet and an outlet restarts bit
for bit, with places filled at the inlet and particles freed at the outlet on both sides of the
checkpoint; bad input is named before any work. The open channel's physics is its default run's
check (tests/test_defaults.py)."""

import dataclasses
import sys
import types

import h5py
import numpy as np
import pytest

from warpsph.params import ParameterError, resolve
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.terms.open_boundaries import FREE, INLET, OpenBoundaries

QUIET = {"device": "cpu", "quiet": True, "log": lambda *_: None}
SHORT = {"n_across": "10", "t_end": "0.1", "frames": "4"}  # 1530 steps: a few hundred places filled and freed


def test_a_run_with_an_inlet_and_an_outlet_restarts_bit_for_bit(tmp_path):
    scene = get_scenario("open_channel")
    full = run(scene, SHORT, out_dir=str(tmp_path / "full"), **QUIET)
    half = run(scene, SHORT, out_dir=str(tmp_path / "half"), stop_step=full.steps // 2, **QUIET)
    n = len(full.final["pid"])
    made_before = int(np.sum(half.final["pid"] >= n))  # ids past the count: places filled at the inlet
    resumed = run(scene, SHORT, out_dir=str(tmp_path / "half"), restart=half.checkpoint, **QUIET)
    for name in ("x", "v", "pid", "open_role", "open_spawn", "open_velocity", "open_queue"):
        assert np.array_equal(resumed.final[name], full.final[name]), name
    made = full.final["pid"] >= n
    assert made_before > 20 and made.sum() > made_before
    # the inlet buffer keeps its 10 lanes x 4 places (a support and a spacing deep) filled: none lost
    assert np.sum(full.final["open_role"] == FREE) > 0 and np.sum(full.final["open_role"] == INLET) == 40
    assert len(np.unique(full.final["pid"])) == n  # no id twice
    with h5py.File(full.path) as f:  # every frame holds every particle, its role and its id
        g = f["particles/all"]
        assert g["open_role/value"].shape == g["id/value"].shape == (5, n)  # t = 0 and the 4 frames


def term_and_model(**change):
    scene = get_scenario("open_channel")
    setup = scene.setup(resolve(scene.params, {"n_across": "10"}))
    term = next(t for t in setup.model.terms if isinstance(t, OpenBoundaries))
    return dataclasses.replace(term, **change), setup.model


@pytest.mark.parametrize("change, message", [({"depth_in": 1e-4}, "'depth_in'"), ({"depth_out": 0.0}, "'depth_out'"),
                                             ({"x_out": -1.0}, "'x_out'"), ({"site_spacing": 1e-4}, "'site_spacing'")])
def test_bad_open_boundaries_are_named(change, message):
    term, model = term_and_model(**change)
    with pytest.raises(ParameterError, match=message):
        term.check(model)


def test_open_boundaries_refuse_ensembles_and_ranks(monkeypatch):
    term, model = term_and_model()
    with pytest.raises(ParameterError, match="batched ensemble"):
        term.check(model.batch([1, 2]))
    world = types.SimpleNamespace(Get_size=lambda: 2)
    monkeypatch.setitem(sys.modules, "mpi4py.MPI", types.SimpleNamespace(COMM_WORLD=world))
    with pytest.raises(ParameterError, match="one rank"):
        term.check(model)
