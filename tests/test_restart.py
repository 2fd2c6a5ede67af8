"""A run stopped half-way and restarted from its checkpoint ends bit for bit where the
uninterrupted run ends (CPU)."""

import h5py
import numpy as np
import pytest

from warpsph.run import run
from warpsph.scenarios import get_scenario

CASES = {"poiseuille": {"n_across": "20", "t_out": "0.01,0.02"},  # 64 steps in two output intervals
         # the vortex carries particles across cells: the list builds after the checkpoint re-sort them
         "taylor_green": {"n_side": "20", "t_end": "0.3", "outputs": "2", "perturb": "0.05", "method": "wcsph",
                          "kernel": "quintic", "h_over_dx": "1"},  # 336 steps
         # the last force pass's dn/dt and the last drift's shift are part of the state (the next step reads them)
         "taylor_green,shifting": {"n_side": "20", "t_end": "0.3", "outputs": "2", "perturb": "0.05",
                                   "kernel": "quintic", "h_over_dx": "1",
                                   "shifting": "1.5", "density": "continuity"}}


@pytest.mark.parametrize("name,search", [("poiseuille", "lists"), ("taylor_green", "lists"), ("taylor_green", "cells"),
                                         ("taylor_green,shifting", "lists")])
def test_restart_continues_bitwise(tmp_path, name, search):
    sc, PARAMS = get_scenario(name.split(",")[0]), CASES[name]
    quiet = {"device": "cpu", "quiet": True, "log": lambda *_: None, "search": search}
    full = run(sc, PARAMS, out_dir=str(tmp_path / "full"), **quiet)
    half = run(sc, PARAMS, out_dir=str(tmp_path / "half"), stop_step=full.steps // 2, **quiet)
    assert half.steps == full.steps // 2 and half.path.endswith(".part")
    with h5py.File(half.path) as f:
        assert f["parameters"].attrs["status"] == "stopped"
    resumed = run(sc, PARAMS, out_dir=str(tmp_path / "half"), restart=half.checkpoint, **quiet)
    assert resumed.steps == full.steps
    for name in ("x", "x_carry", "v", "a", "v_carry"):
        assert np.array_equal(resumed.final[name], full.final[name]), name
    assert not np.array_equal(half.final["x"], full.final["x"])  # it did move on
    with h5py.File(resumed.path) as f, h5py.File(full.path) as g:
        for field in ("position", "velocity"):
            assert np.array_equal(f[f"particles/all/{field}/value"][:], g[f"particles/all/{field}/value"][:])
            assert np.array_equal(f[f"particles/all/{field}/step"][:], g[f"particles/all/{field}/step"][:])
        assert f["parameters"].attrs["status"] == "complete"


def test_study_work_folder_reads_back_and_continues(tmp_path):
    """``warpsph validate --work``: a study's complete run is read back, not run again; a stopped one
    continues from its checkpoint to the numbers of the uninterrupted run; ``--set`` is checked."""
    from warpsph import studies
    from warpsph.params import ParameterError

    def compute(table, device, log, n_across=20):
        table["run"] = studies.run_case("poiseuille", {**CASES["poiseuille"], "n_across": str(n_across)}, device, log)

    studies.register("work-folder-test", compute, lambda tables, axes: None)
    try:
        lines = []
        go = dict(out=str(tmp_path / "out"), device="cpu", log=lines.append, work=str(tmp_path / "work"))
        fresh = studies.run_study("work-folder-test", settings=["n_across=16"], **go)["run"]
        assert fresh["steps"] > 0 and fresh["commit"] and not any("read back" in line or "continued" in line
                                                                  for line in lines)
        again = studies.run_study("work-folder-test", settings=["n_across=16"], **go)["run"]
        assert any("read back" in line for line in lines) and again["steps"] == fresh["steps"]
        assert again["l2_error"] == fresh["l2_error"]
        folder = tmp_path / "work" / "work-folder-test.cpu" / studies.run_name(
            "poiseuille", {**CASES["poiseuille"], "n_across": "20"})
        half = run(get_scenario("poiseuille"), {**CASES["poiseuille"], "n_across": "20"}, out_dir=str(folder),
                   device="cpu", quiet=True, log=lambda *_: None, stop_step=30)
        assert half.path.endswith(".part")
        continued = studies.run_study("work-folder-test", **go)["run"]
        assert any("continued from the checkpoint" in line for line in lines)
        whole = studies.run_case("poiseuille", {**CASES["poiseuille"], "n_across": "20"}, "cpu", lines.append)
        assert continued["steps"] == whole["steps"] and continued["l2_error"] == whole["l2_error"]
        for bad in (["n_across"], ["width=2"], ["n_across=1,a"], ["n_across=2.5"]):
            with pytest.raises(ParameterError, match="--set"):
                studies.run_study("work-folder-test", settings=bad, **go)
    finally:
        studies.STUDIES.pop("work-folder-test")
