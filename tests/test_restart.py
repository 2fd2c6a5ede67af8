"""A run stopped half-way and restarted from its checkpoint ends bit for bit where the
uninterrupted run ends (CPU)."""

import h5py
import numpy as np
import pytest

from warpsph.run import run
from warpsph.scenarios import get_scenario

CASES = {"poiseuille": {"n_across": "20", "t_out": "0.01,0.02"},  # 64 steps in two output intervals
         # the vortex carries particles across cells: the list builds after the checkpoint re-sort them
         "taylor_green": {"n_side": "20", "t_end": "0.3", "outputs": "2", "perturb": "0.05"}}  # 336 steps


@pytest.mark.parametrize("name,search", [("poiseuille", "lists"), ("taylor_green", "lists"), ("taylor_green", "cells")])
def test_restart_continues_bitwise(tmp_path, name, search):
    sc, PARAMS = get_scenario(name), CASES[name]
    quiet = {"device": "cpu", "quiet": True, "log": lambda *_: None, "search": search}
    full = run(sc, PARAMS, out_dir=str(tmp_path / "full"), **quiet)
    half = run(sc, PARAMS, out_dir=str(tmp_path / "half"), stop_step=full.steps // 2, **quiet)
    assert half.steps == full.steps // 2 and half.path.endswith(".part")
    with h5py.File(half.path) as f:
        assert f["parameters"].attrs["status"] == "stopped"
    resumed = run(sc, PARAMS, out_dir=str(tmp_path / "half"), restart=half.checkpoint, **quiet)
    assert resumed.steps == full.steps
    for name in ("x", "v", "a", "v_carry"):
        assert np.array_equal(resumed.final[name], full.final[name]), name
    assert not np.array_equal(half.final["x"], full.final["x"])  # it did move on
    with h5py.File(resumed.path) as f, h5py.File(full.path) as g:
        for field in ("position", "velocity"):
            assert np.array_equal(f[f"particles/all/{field}/value"][:], g[f"particles/all/{field}/value"][:])
            assert np.array_equal(f[f"particles/all/{field}/step"][:], g[f"particles/all/{field}/step"][:])
        assert f["parameters"].attrs["status"] == "complete"
