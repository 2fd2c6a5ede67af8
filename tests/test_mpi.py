"""Several MPI ranks (CPU): a run cut into slabs equals the one-rank run to float32 rounding, with
and without random stresses; migrations conserve particles and momentum; a checkpoint written by
two ranks continues on one and on two; ensembles average independent realisations.

Each distributed run is ``mpirun -n 2 python -m warpsph.cli run ...`` in a subprocess
(``warpsph.parallel.mpirun_command`` holds the flags OpenMPI needs as root in a container)."""

import importlib.util
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from warpsph.params import ParameterError, resolve
from warpsph.parallel.decomposition import plan_slabs
from warpsph.parallel.launch import mpirun_command
from warpsph.run import run
from warpsph.scenarios import get_scenario

pytestmark = pytest.mark.skipif(shutil.which("mpirun") is None or importlib.util.find_spec("mpi4py") is None,
                                reason="needs MPI (mpirun) and mpi4py: apt-get install openmpi-bin libopenmpi-dev; "
                                       "pip install mpi4py")

QUIET = {"device": "cpu", "quiet": True, "log": lambda *_: None}
POISEUILLE = {"n_across": "20", "t_out": "0.01,0.02"}  # 64 steps
# a box whose particles cross the slab edges: v_rms dt steps ~ 1 dx over the run (132 steps)
BOX = {"n_side": "12", "v_rms": "1e-2", "t_out": "0.05,0.1"}
THERMAL = {"n_side": "12", "t_end": "2e-5", "frames": "4"}  # 160 steps with random stresses


def sets(overrides: dict) -> list:
    return [a for k, v in overrides.items() for a in ("--set", f"{k}={v}")]


def mpi_run(scenario, overrides, out, *extra, ranks=2, launcher=True):
    """``warpsph run`` on ``ranks`` ranks (``launcher=False``: through ``--ranks``, which re-launches)."""
    cli = [sys.executable, "-P", "-m", "warpsph.cli", "run", scenario, *sets(overrides), "--out", str(out), "--quiet", *extra]
    cmd = mpirun_command(ranks) + cli if launcher else cli + ["--ranks", str(ranks)]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMI"))}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def frames(path, field):
    with h5py.File(path) as f:
        return f[f"particles/all/{field}/value"][:].astype(np.float64)


def relative(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


@pytest.mark.mpi
@pytest.mark.parametrize("axis", ["x", "y"])
def test_poiseuille_on_two_ranks_equals_one_rank(axis, tmp_path):
    # x: a periodic seam between the ranks, walls in both slabs; y: across the channel, a wall on each end rank
    one = run(get_scenario("poiseuille"), POISEUILLE, out_dir=str(tmp_path / "one"), **QUIET)
    mpi_run("poiseuille", POISEUILLE, tmp_path / "two", "--split-axis", axis)
    two = str(tmp_path / "two" / "poiseuille.h5")
    dv = relative(frames(one.path, "velocity"), frames(two, "velocity"))
    dx = relative(frames(one.path, "position"), frames(two, "position"))
    print(f"\nPoiseuille, 2 ranks along {axis} against 1 rank: max|dv|/max|v| = {dv:.2e}, max|dx|/max|x| = {dx:.2e}")
    assert np.max(np.abs(frames(two, "velocity"))) > 1e-6  # the flow has started
    assert dv < 1e-5 and dx < 1e-6  # float32 rounding of sums taken in another order (measured 1e-7)
    with h5py.File(two) as f:
        assert np.array_equal(f["particles/all/id/value"][-1], np.arange(len(one.final["pid"])))
        assert np.allclose(f["results/l2_error"][:], one.results["l2_error"], rtol=1e-4)


@pytest.mark.parametrize("name, overrides, bound", [("poiseuille", POISEUILLE, 1e-5), ("box", BOX, 1e-4)],
                         ids=["walls", "periodic"])
def test_one_slab_in_this_process_is_the_run_on_the_device(name, overrides, bound, tmp_path):
    # warpsph.parallel.halo on one rank, MPI.COMM_SELF in the test's own process (no mpirun): the
    # slab along y between Poiseuille's walls has no neighbours; the box's periodic slab is its own
    # neighbour across the seam, its halo the periodic images it sends itself at every list build
    # (the particles cross the seam: 132 steps at v_rms dt ~ 1 dx). The same pairs summed in
    # another order: float32 rounding, measured 1.1e-7 (Poiseuille) and 1.0e-5 (the box, whose flow
    # amplifies it: 1 against 2 ranks 1.6e-5, restart_from_two_ranks_on_one_and_two_ranks);
    # a halo short of the list radius leaves the seam's particles without neighbours, O(1) off
    from mpi4py import MPI

    one = run(get_scenario(name), overrides, out_dir=str(tmp_path / "device"), **QUIET)
    slab = run(get_scenario(name), overrides, out_dir=str(tmp_path / "slab"), comm=MPI.COMM_SELF, **QUIET)
    assert slab.steps == one.steps
    axis = "y" if name == "poiseuille" else "x"  # the longest
    with h5py.File(slab.path) as f:
        assert f["parameters"].attrs["ranks"] == 1 and f["parameters"].attrs["split_axis"] == axis
        assert np.array_equal(f["particles/all/id/value"][-1], np.arange(len(one.final["pid"])))
    assert relative(frames(one.path, "velocity"), frames(slab.path, "velocity")) < bound
    assert relative(frames(one.path, "position"), frames(slab.path, "position")) < 1e-6


@pytest.mark.mpi
def test_random_stresses_do_not_depend_on_the_rank_count(tmp_path):
    one = run(get_scenario("thermal_box"), THERMAL, out_dir=str(tmp_path / "one"), **QUIET)
    other_seed = run(get_scenario("thermal_box"), {**THERMAL, "seed": "2"}, out_dir=str(tmp_path / "seed2"), **QUIET)
    mpi_run("thermal_box", THERMAL, tmp_path / "two")
    v1, v2 = frames(one.path, "velocity")[-1], frames(str(tmp_path / "two" / "thermal_box.h5"), "velocity")[-1]
    dv = relative(v1, v2)
    print(f"\nthermal_box, 2 ranks against 1 rank, same seed: max|dv|/max|v| = {dv:.2e}")
    assert dv < 1e-5  # the same pair noise (keyed by ids) on every rank (measured 2.6e-7)
    assert relative(v1, frames(other_seed.path, "velocity")[-1]) > 0.5  # the velocities are the noise's


@pytest.mark.mpi
@pytest.mark.parametrize("name, overrides, axis", [
    ("poiseuille", {**POISEUILLE, "density": "continuity"}, "y"),  # a wall on each rank
    ("thermal_box", {"n_side": "12", "t_end": "1.25e-5", "frames": "4", "density": "continuity"}, "x"),  # 100 steps
])
def test_two_ranks_with_the_continuity_equation_equal_one_rank(name, overrides, axis, tmp_path, device):
    # n carried by dn/dt (the continuity term's density stages) and, on CUDA, each stretch of the step
    # between two halo exchanges replayed as a CUDA graph on each rank (two ranks share one GPU).
    # The same pair forces and noise, summed in another order: float32 rounding, measured 1.1e-7
    # (Poiseuille) and 2.6e-7 (thermal box); the bound is the engine issue's 1e-6
    one = run(get_scenario(name), overrides, out_dir=str(tmp_path / "one"), **{**QUIET, "device": device})
    mpi_run(name, overrides, tmp_path / "two", "--split-axis", axis, "--device", device)
    two = str(tmp_path / "two" / f"{name}.h5")
    for field in ("velocity", "number_density"):
        d = relative(frames(one.path, field), frames(two, field))
        print(f"\n{name} with the continuity equation, 2 ranks against 1 on {device}: {field} max|d|/max = {d:.2e}")
        assert d < 1e-6
    assert np.max(np.abs(frames(two, "velocity"))) > 0  # it moved
    with h5py.File(two) as f:
        assert "continuity" in f["parameters"].attrs["terms"]


def box_runs(root):
    """A box with migrations on 2 ranks: uninterrupted; stopped at step 67 (between list builds);
    resumed on 2 ranks; resumed on 1 rank; and a 1-rank run stopped at 67 resumed on 2 ranks; all
    under ``root``, the run resumed on 1 rank returned."""
    mpi_run("box", BOX, root / "full")
    mpi_run("box", BOX, root / "half", "--stop-step", "67")
    ckpt = root / "half" / "box.checkpoint.h5"
    shutil.copytree(root / "half", root / "resumed2")
    mpi_run("box", BOX, root / "resumed2", "--restart", str(root / "resumed2" / "box.checkpoint.h5"))
    resumed1 = run(get_scenario("box"), BOX, out_dir=str(root / "resumed1"), restart=str(ckpt), **QUIET)
    run(get_scenario("box"), BOX, out_dir=str(root / "one_half"), stop_step=67, **QUIET)
    mpi_run("box", BOX, root / "one_half", "--restart", str(root / "one_half" / "box.checkpoint.h5"))
    return resumed1


@pytest.mark.mpi
@pytest.mark.slow  # the box's five runs (box_runs): 16 s of CPU time
def test_a_box_on_two_ranks_migrates_and_restarts_on_either_rank_count(tmp_path):
    # one test for the three checks of the same five runs, so that no two workers each make them
    resumed1 = box_runs(tmp_path)
    migration_conserves_particles_and_momentum(tmp_path)
    restart_from_two_ranks_on_one_and_two_ranks(tmp_path, resumed1)
    restart_from_one_rank_on_two_ranks(tmp_path)


def migration_conserves_particles_and_momentum(root):
    path = str(root / "full" / "box.h5")
    x, v = frames(path, "position"), frames(path, "velocity")
    with h5py.File(path) as f:
        mass = f["particles/all/mass"][:].astype(np.float64)
        ids = f["particles/all/id/value"][:]
        migrated = int(f["parameters"].attrs["migrated"])
        length = f["particles/all/box/edges/value"][0, 0]
    slab = np.floor(x[:, :, 0] / (length / 2))
    crossed = int(np.count_nonzero(slab[-1] != slab[0]))
    momentum = np.einsum("i,tij->tj", mass, v)
    drift = np.max(np.abs(momentum - momentum[0])) / np.sum(mass * np.linalg.norm(v[0], axis=1))
    print(f"\nbox on 2 ranks: {migrated} migrations, {crossed} particles in the other slab at the end, "
          f"momentum drift / sum m|v| = {drift:.1e}")
    assert migrated > 0 and crossed > 0
    assert all(np.array_equal(frame, np.arange(len(mass))) for frame in ids)  # every particle once, none lost
    assert drift < 1e-6  # pair forces across the slab edges are antisymmetric (float32 sums: ~1e-8)


def restart_from_two_ranks_on_one_and_two_ranks(root, resumed1):
    full = str(root / "full" / "box.h5")
    half = frames(str(root / "half" / "box.h5.part"), "velocity")
    with h5py.File(root / "half" / "box.checkpoint.h5") as f:
        assert int(f.attrs["step"]) == 67
    for name, path in (("2 ranks", str(root / "resumed2" / "box.h5")), ("1 rank", resumed1.path)):
        for field in ("velocity", "position"):
            d = relative(frames(full, field)[-1], frames(path, field)[-1])
            print(f"\nrestart of a 2-rank checkpoint on {name}: {field} max|d|/max = {d:.1e}")
            # bit for bit on 2 ranks (same slabs, lists and sums); on 1 rank float32 rounding of
            # 65 steps of a flow that amplifies it (1 against 2 ranks from t = 0: 1.6e-5)
            assert d < (1e-12 if name == "2 ranks" else 1e-4)
    assert relative(frames(full, "velocity")[-1], half[-1]) > 1e-3  # it did move on after the stop


def restart_from_one_rank_on_two_ranks(root):
    d = relative(frames(str(root / "full" / "box.h5"), "velocity")[-1],
                 frames(str(root / "one_half" / "box.h5"), "velocity")[-1])
    print(f"\nrestart of a 1-rank checkpoint on 2 ranks: velocity max|d|/max = {d:.1e}")
    assert d < 1e-4  # float32 rounding amplified by the flow, as above


@pytest.mark.mpi
def test_ensemble_of_thermal_boxes(tmp_path):
    overrides = {"n_side": "8", "frames": "50"}
    out = mpi_run("thermal_box", overrides, tmp_path, "--ensemble", "4", launcher=False)  # --ranks 2 re-launches
    assert "temperature_over_kT" in out
    with h5py.File(tmp_path / "thermal_box.ensemble.h5") as f:
        per_run = f["realisations/temperature_over_kT"][:]
        mean, err = f["mean/temperature_over_kT"][:], f["stderr/temperature_over_kT"][:]
        assert list(f["seed"][:]) == [1, 2, 3, 4]
    for k in range(4):
        with h5py.File(tmp_path / f"realisation_{k}" / "thermal_box.h5") as f:
            assert np.array_equal(f["results/temperature_over_kT"][:], per_run[k])
            assert f["parameters"].attrs["seed"] == 1 + k
    assert len(np.unique(per_run[:, 0])) == 4  # independent realisations
    assert np.allclose(mean, per_run.mean(axis=0)) and np.allclose(err, per_run.std(axis=0, ddof=1) / 2)
    print(f"\nthermal_box ensemble of 4: kinetic temperature / kT = {mean} +- {err}")
    assert np.all(np.abs(mean - 1) < 5 * err) and np.all(err < 0.05)  # equipartition


def test_too_many_ranks_is_a_clear_error():
    sc = get_scenario("poiseuille")
    setup = sc.setup(resolve(sc.params, {}))
    support = setup.model.fluid.support
    # 8 dx along the periodic x, halo 3.3 dx: two slabs fit, three do not
    assert plan_slabs(setup.domain, 2, support, 2, axis=0).ranks == 2
    with pytest.raises(ParameterError, match=r"--ranks 3: .*along x .*allowed: --ranks <= 2"):
        plan_slabs(setup.domain, 2, support, 3, axis=0)
    with pytest.raises(ParameterError, match=r"--ranks 20: .*non-periodic.*allowed: --ranks <= 13"):
        plan_slabs(setup.domain, 2, support, 20, axis=1)
    with pytest.raises(ParameterError, match=r"--split-axis z: allowed: one of x, y"):
        plan_slabs(setup.domain, 2, support, 2, axis=2)
