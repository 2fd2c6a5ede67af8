"""Batched ensembles: the members of ``warpsph run --ensemble N`` advance in the same launches, and
each gives bit for bit the numbers of its run alone on the same device, its list builds (at its
own steps), its cell order and its noise included."""

import h5py
import numpy as np
import pytest

from warpsph.cli import main
from warpsph.ensemble import ensemble
from warpsph.params import ParameterError
from warpsph.run import run, run_batch
from warpsph.scenario import Scenario
from warpsph.scenarios import get_scenario
from warpsph.solver import InstabilityError, Solver

QUIET = {"quiet": True, "log": lambda *_: None}
CASES = {
    # particles that move ~ a skin in a few steps: each member rebuilds at its own steps; the
    # continuity equation re-sums n at each of its builds only
    "box": {"n_side": 12, "v_rms": 1e-3, "t_out": (0.5, 1.0), "density": "continuity"},
    # walls, two phases and the random stress (its wall friction's noise partner)
    "wall_drop": {"n_x": 24, "n_y": 12, "drop_radius": 4e-5, "kT": 1e-15, "t_out": (2e-3, 4e-3)},
}


@pytest.mark.parametrize("search", ["lists", "cells"])  # the batch's search; its members alone walk lists
@pytest.mark.parametrize("name", CASES)
def test_batched_members_give_the_numbers_of_their_runs_alone(name, search, device, tmp_path, monkeypatch):
    builds = []
    rebuild = Solver.rebuild

    def recorded(solver, members=None):
        builds.append(None if members is None else tuple(int(m) for m in members))
        return rebuild(solver, members)

    monkeypatch.setattr(Solver, "rebuild", recorded)
    seeds = (3, 4, 5)
    batch = run_batch(get_scenario(name), CASES[name], seeds, out_dir=str(tmp_path / "batch"), device=device,
                      search=search, **QUIET)
    partial = [b for b in builds if b is not None and 0 < sum(b) < len(seeds)]
    assert len(partial) >= 3  # members rebuilt at steps of their own
    for k, seed in enumerate(seeds):
        alone = run(get_scenario(name), {**CASES[name], "seed": seed}, out_dir=str(tmp_path / f"alone_{k}"),
                    device=device, **QUIET)
        assert batch[k].steps == alone.steps
        assert batch[k].path == str(tmp_path / "batch" / f"realisation_{k}" / f"{name}.h5")
        for field, values in alone.final.items():
            assert np.array_equal(batch[k].final[field], values), field
        with h5py.File(batch[k].path) as b, h5py.File(alone.path) as a:
            assert b["parameters"].attrs["seed"] == seed
            for frame in ("position", "velocity"):
                assert np.array_equal(b[f"particles/all/{frame}/value"][:], a[f"particles/all/{frame}/value"][:])
    assert not np.array_equal(batch[0].final["v"], batch[1].final["v"])  # the seeds draw apart


def test_members_share_one_set_up():
    # the seed of the Taylor-Green vortex displaces its lattice: members cannot share a calibration
    with pytest.raises(ParameterError, match=r"member 1 \(seed 2\) differs from member 0 in its initial positions"):
        run_batch(get_scenario("taylor_green"), {"n_side": 8, "perturb": 0.1}, [1, 2], out_dir="unused", device="cpu",
                  **QUIET)


def test_ensemble_on_one_device_from_the_command_line(tmp_path, capsys):
    assert main(["run", "thermal_box", "--ensemble", "3", "--set", "n_side=8", "--set", "frames=20", "--set",
                 "t_end=2e-5", "--device", "cpu", "--quiet", "--out", str(tmp_path)]) == 0
    assert "temperature_over_kT" in capsys.readouterr().out
    with h5py.File(tmp_path / "thermal_box.ensemble.h5") as f:
        per_run = f["realisations/temperature_over_kT"][:]
        assert list(f["seed"][:]) == [1, 2, 3] and f.attrs["ranks"] == 1
    for k in range(3):
        with h5py.File(tmp_path / f"realisation_{k}" / "thermal_box.h5") as f:
            assert np.array_equal(f["results/temperature_over_kT"][:], per_run[k])
    assert len(np.unique(per_run[:, 0])) == 3  # independent realisations


def test_an_unstable_member_is_named(tmp_path):
    # member 1 (seed 2) starts with one particle far faster than the time-step limits allow (it, or
    # a neighbour its viscous drag throws, breaks the list's limit)
    box = get_scenario("box")

    def setup(p):
        s = box.setup(p)
        if p["seed"] == 2:
            s.particles["v"][7] = (50.0, 0.0, 0.0)
        return s

    shot = Scenario("shot", "one member's particle shot through its box", box.params, setup)
    with pytest.raises(InstabilityError, match=r"unstable at step 0: particle \d+ of member 1 \(seed 2\): a particle "
                                               r"moved more than half the Verlet skin"):
        run_batch(shot, {"n_side": 12}, [1, 2, 3], out_dir=str(tmp_path), device="cpu", **QUIET)


def test_ensembles_are_batches_of_particle_flows():
    with pytest.raises(ParameterError, match=r"scenario 'poiseuille' has no 'seed' parameter"):
        ensemble(get_scenario("poiseuille"), {}, realisations=2, device="cpu", **QUIET)
    with pytest.raises(ParameterError, match=r"scenario 'nonlocal_diffusion' is not a particle flow"):
        ensemble(get_scenario("nonlocal_diffusion"), {}, realisations=2, device="cpu", **QUIET)
