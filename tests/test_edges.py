"""Bad and edge input on the command line (issue #41): each is refused before any work with exit
status 2 and one line on stderr naming the option or parameter, the value and what is allowed, no
traceback and no file left half-written; an earlier result is replaced only with --overwrite;
render writes beside the run; a corrupt file is named with what could not be read."""

import glob
import importlib.util
import os
import shutil
import subprocess
import sys
import time

import h5py
import pytest
import warp as wp

from warpsph.cli import main
from warpsph.progress import CompileNotice

QUICK = ["--set", "n_side=16", "--set", "t_out=0.01", "--device", "cpu", "--quiet"]  # a box of 256 particles, 1 step


def cli(capsys, *argv) -> tuple:
    """(exit status, stdout, stderr's lines) of ``warpsph ARGV``, in this process."""
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err.splitlines()


def refused(capsys, *argv, names=()) -> str:
    """The one line of a refused command, which holds each of ``names``."""
    status, out, err = cli(capsys, *argv)
    assert status == 2 and len(err) == 1 and "Traceback" not in out + "\n".join(err), (status, out, err)
    for name in names:
        assert name in err[0], (name, err[0])
    return err[0]


def half_written(folder) -> list:
    return glob.glob(os.path.join(folder, "**", "*.tmp"), recursive=True) + glob.glob(
        os.path.join(folder, "**", "*.part*"), recursive=True)


@pytest.fixture(scope="module")
def box_run(tmp_path_factory):
    """A complete run of the quick box: its H5MD file."""
    folder = tmp_path_factory.mktemp("box")
    assert main(["run", "box", *QUICK, "--out", str(folder)]) == 0
    return str(folder / "box.h5")


@pytest.mark.parametrize("argv, names", [
    (["--set", "t_out=0.2,0.1"], ["parameter 't_out' = (0.2, 0.1) [s]", "strictly increasing"]),
    (["--set", "t_out=0.5,0.1"], ["parameter 't_out' = (0.5, 0.1) [s]", "strictly increasing"]),
    (["--set", "t_out="], ["parameter 't_out' = () [s]", "one or more numbers"]),
    (["--set", "t_out=0.1,nan"], ["parameter 't_out' = (0.1, nan) [s]", "all finite"]),
    (["--checkpoint-every", "0"], ["--checkpoint-every '0'", "allowed: an integer >= 1"]),
    (["--checkpoint-every", "-5"], ["--checkpoint-every '-5'", "allowed: an integer >= 1"]),
    (["--stop-step", "0"], ["--stop-step '0'", "allowed: an integer >= 1"]),
    (["--stop-step", "-1"], ["--stop-step '-1'", "allowed: an integer >= 1"]),
    (["--set", "dim=3", "--set", "n_side=4096"], ["n_side = 4096", "6.872e+10 particles need about", "GB free",
                                                  "allowed: fewer particles"]),
    (["--ranks", "2", "--search", "cells"], ["--search cells runs on one device"]),
    (["--ranks", str(len(os.sched_getaffinity(0)) + 1)], ["--ranks", "cores", "--oversubscribe"]),
    (["--device", "cuda:99"], ["--device 'cuda:99'", "allowed: cpu"]),
])
def test_bad_run_options_and_parameters(tmp_path, capsys, argv, names):
    refused(capsys, "run", "box", *argv, "--out", tmp_path / "out", names=names)
    assert not (tmp_path / "out").exists()  # stopped before any work


def test_a_scalar_where_output_times_belong_in_a_setup_file(tmp_path, capsys):
    setup = tmp_path / "box.toml"
    setup.write_text('scenario = "box"\n[parameters]\nt_out = 0.1\n')
    refused(capsys, "run", setup, "--out", tmp_path / "out",
            names=["parameter 't_out' = 0.1", "must be a list of numbers, like the default [20.0, 40.0, 60.0, 80.0]"])
    assert not (tmp_path / "out").exists()


def test_infinite_width_is_refused_as_not_finite(tmp_path, capsys):
    refused(capsys, "run", "poiseuille", "--set", "width=inf", "--out", tmp_path,
            names=["parameter 'width' = inf [m]", "must be a finite number > 0"])


def test_output_folders(tmp_path, capsys):
    """--out: a missing folder is made; a file, or a place that cannot be written, is refused by name."""
    (tmp_path / "file").write_text("")
    refused(capsys, "run", "box", "--out", tmp_path / "file", names=[f"{tmp_path / 'file'} is a file, not a folder"])
    refused(capsys, "run", "box", "--out", tmp_path / "file" / "x", names=["is a file, not a folder"])
    if os.path.isdir("/proc"):  # not writable, even by root
        refused(capsys, "run", "box", "--out", "/proc/warpsph",
                names=["--out '/proc/warpsph'", "cannot write in /proc"])
    status, out, _ = cli(capsys, "run", "box", *QUICK, "--out", tmp_path / "new" / "deeper")
    assert status == 0 and (tmp_path / "new" / "deeper" / "box.h5").exists()


def test_rerun_needs_overwrite(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli(capsys, "run", "box", *QUICK, "--out", out)[0] == 0
    first = (out / "box.h5").stat().st_mtime_ns
    refused(capsys, "run", "box", *QUICK, "--out", out,
            names=[f"{out / 'box.h5'} holds an earlier run's result", "--overwrite", "another --out"])
    assert (out / "box.h5").stat().st_mtime_ns == first  # untouched
    assert cli(capsys, "run", "box", *QUICK, "--out", out, "--overwrite")[0] == 0
    assert (out / "box.h5").stat().st_mtime_ns != first and not half_written(out)
    # a stopped run: its rerun is refused, naming the command that continues it
    stopped = tmp_path / "stopped"
    assert cli(capsys, "run", "box", *QUICK[:2], "--set", "t_out=0.5", *QUICK[4:], "--stop-step", "3", "--out",
               stopped)[0] == 0
    refused(capsys, "run", "box", *QUICK[:2], "--set", "t_out=0.5", *QUICK[4:], "--out", stopped,
            names=[f"--restart {stopped / 'box.checkpoint.h5'} to continue it"])


def test_render_options_and_output(box_run, tmp_path, capsys):
    refused(capsys, "render", box_run, "--fps", "0", names=["--fps '0'", "allowed: an integer >= 1"])
    refused(capsys, "render", box_run, "--size", "0x0", names=["--size '0x0'", "each an integer from 16 to 8192"])
    refused(capsys, "render", box_run, "--out", tmp_path / "x.avi",
            names=[".avi is not a format this writes", "NAME.mp4 or NAME.gif, or a folder"])
    refused(capsys, "render", tmp_path / "missing.h5", names=["run", "no such file"])
    # into a folder that does not exist yet
    status, out, _ = cli(capsys, "render", box_run, "--out", tmp_path / "new" / "movie.gif", "--size", "64x48")
    assert status == 0 and (tmp_path / "new" / "movie.gif").stat().st_size > 0
    assert not half_written(tmp_path)
    refused(capsys, "render", box_run, "--out", tmp_path / "new" / "movie.gif", names=["--overwrite"])
    # without --out: beside the run
    beside = box_run[:-3] + ".mp4"
    status, out, _ = cli(capsys, "render", box_run, "--size", "64x48")
    assert status == 0 and os.path.getsize(beside) > 0 and f"wrote {beside}" in out
    refused(capsys, "render", box_run, names=[f"--out {beside}: holds an earlier rendering", "--overwrite"])
    assert cli(capsys, "render", box_run, "--size", "64x48", "--overwrite")[0] == 0


def test_corrupt_and_foreign_files_are_named(box_run, tmp_path, capsys):
    corrupt = tmp_path / "corrupt.h5"
    shutil.copyfile(box_run, corrupt)
    with h5py.File(corrupt, "r") as f:  # the object header of the positions
        header = h5py.h5o.get_info(f["particles/all/position/value"].id).addr
    with open(corrupt, "r+b") as f:
        f.seek(header)
        f.write(b"\xff" * 64)
    for command in ("info", "render"):
        refused(capsys, command, corrupt, names=[f"{corrupt}: cannot read /particles/all/position/value"])
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = 1
    refused(capsys, "info", foreign, names=[f"{foreign}: not an H5MD particle file"])
    checkpoint = tmp_path / "box.checkpoint.h5"
    shutil.copyfile(os.path.join(os.path.dirname(box_run), "box.checkpoint.h5"), checkpoint)
    with h5py.File(checkpoint, "r") as f:
        header = h5py.h5o.get_info(f["v"].id).addr
    with open(checkpoint, "r+b") as f:
        f.seek(header)
        f.write(b"\xff" * 64)
    refused(capsys, "run", "box", *QUICK, "--restart", checkpoint, "--out", tmp_path / "out",
            names=[f"restart file '{checkpoint}'", "cannot read its dataset 'v'"])


def test_no_cuda_warning_without_verbose():
    """Warp's warning that there is no CUDA driver (a machine without a GPU) is hidden without --verbose."""
    quiet = subprocess.run([sys.executable, "-P", "-m", "warpsph.cli", "list"], capture_output=True, text=True)
    assert quiet.returncode == 0 and "CUDA driver" not in quiet.stdout + quiet.stderr


def test_compiling_is_announced(tmp_path, monkeypatch):
    """While Warp builds a module for this process (a build folder of its pid in the kernel cache),
    the run says once that it is compiling."""
    monkeypatch.setattr(wp.config, "kernel_cache_dir", str(tmp_path))
    lines = []
    notice = CompileNotice(lines.append, "cpu")
    try:
        time.sleep(0.5)
        assert lines == []
        (tmp_path / f"wp_module_abc_p{os.getpid()}_t1").mkdir()
        deadline = time.time() + 5
        while not lines and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.5)
    finally:
        notice.stop()
    assert len(lines) == 1 and lines[0].startswith("compiling Warp kernels for this model on cpu")


@pytest.mark.mpi
@pytest.mark.skipif(shutil.which("mpirun") is None or importlib.util.find_spec("mpi4py") is None,
                    reason="needs MPI (mpirun) and mpi4py")
def test_mpi_ranks_refuse_once_and_exit_cleanly(tmp_path):
    """A run refused inside its ranks (an earlier result in --out) says so once, by rank 0, and
    mpirun prints no banner of a failed job."""
    cmd = [sys.executable, "-P", "-m", "warpsph.cli", "run", "box", "--set", "n_side=24", "--set", "t_out=0.01",
           "--device", "cpu", "--quiet", "--ranks", "2", "--out", str(tmp_path)]
    # the environment without an in-process MPI's (mpi4py's singleton in this worker, tests/test_mpi.py, sets
    # OMPI_MCA_ess and PMIX_* in the C environment, which a child would inherit and mpirun then follow)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMI"))}
    first = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert first.returncode == 0, first.stdout + first.stderr
    again = subprocess.run(cmd, capture_output=True, text=True, env=env)
    lines = (again.stdout + again.stderr).splitlines()
    assert again.returncode == 2 and lines == [f"warpsph: error: --out {tmp_path}: {tmp_path / 'box.h5'} holds an "
                                               "earlier run's result; allowed: --overwrite to replace it, another "
                                               "--out"], lines
