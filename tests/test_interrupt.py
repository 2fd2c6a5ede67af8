"""A run stopped by Ctrl-C (SIGINT) stops at the end of a chunk of steps with its checkpoint and
prints the command that continues it, which ``warpsph info`` prints too; continued by that command
it ends bit for bit where the uninterrupted run ends, and its summary counts the steps it took. The
same from the last checkpoint of a run killed by SIGKILL (issue #41)."""

import re
import shlex
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from warpsph.cli import main
from warpsph.info import describe

# a box of 400 particles, 3960 steps (a few seconds on one core), a frame at 0 and at the end
BOX = ["box", "--set", "n_side=20", "--set", "t_out=300", "--device", "cpu", "--quiet"]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("whole")
    assert main(["run", *BOX, "--out", str(folder)]) == 0
    return folder / "box.h5"


def start(folder, checkpoint_every: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-P", "-m", "warpsph.cli", "run", *BOX, "--out", str(folder),
                             "--checkpoint-every", str(checkpoint_every)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_checkpoint(folder, step: int, proc):
    """Until the run's checkpoint is at ``step`` or later (the loop is going)."""
    ckpt = folder / "box.checkpoint.h5"  # whole at every moment: written, then renamed
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if ckpt.exists():
            with h5py.File(ckpt, "r") as f:
                if f.attrs["step"] >= step:
                    return
        time.sleep(0.05)
    pytest.fail(f"no checkpoint at step {step} while the run went (exit status {proc.poll()})")


def continued_equals(command: str, folder, uninterrupted, capsys) -> int:
    """Run ``command`` (a printed continue command); its file equals the uninterrupted run's, bit for
    bit; the first step it took."""
    argv = shlex.split(command)
    assert argv[:2] == ["warpsph", "run"] and f"--out {folder}" in command
    capsys.readouterr()
    assert main(argv[1:] + ["--quiet"]) == 0
    out = capsys.readouterr().out
    taken, first, last = map(int, re.search(r"box: (\d+) steps \(steps (\d+) to (\d+), from the checkpoint\)",
                                            out).groups())
    assert taken == last - first and last == 3960  # the steps it took, not the run's
    with h5py.File(folder / "box.h5") as f, h5py.File(uninterrupted) as g:
        for name in ("position", "velocity", "density", "pressure"):
            for part in ("value", "step", "time"):
                assert np.array_equal(f[f"particles/all/{name}/{part}"][:], g[f"particles/all/{name}/{part}"][:])
        assert f["parameters"].attrs["status"] == "complete"
    with h5py.File(folder / "box.checkpoint.h5") as f, h5py.File(uninterrupted.parent / "box.checkpoint.h5") as g:
        for name in ("x", "x_carry", "v", "v_carry", "a"):
            assert np.array_equal(f[name][:], g[name][:]), name
    return first


def test_ctrl_c_stops_with_a_checkpoint_and_continues_bit_for_bit(tmp_path, uninterrupted, capsys):
    proc = start(tmp_path, 100)
    wait_for_checkpoint(tmp_path, 100, proc)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 130 and "Traceback" not in out + err, err
    lines = err.splitlines()
    assert len(lines) == 1, lines
    step, command = re.fullmatch(rf"warpsph: stopped by Ctrl-C at step (\d+), checkpoint {tmp_path}/box.checkpoint.h5; "
                                 r"continue: (.*)", lines[0]).groups()
    assert 0 < int(step) < 3960 and not (tmp_path / "box.h5").exists()
    info = describe(str(tmp_path / "box.h5.part"))
    assert "status:     stopped on request" in info
    assert f"continue:   {command} (checkpoint at step {step})" in info  # info gives the same command
    assert continued_equals(command, tmp_path, uninterrupted, capsys) == int(step)


def test_sigkill_continues_bit_for_bit_from_the_last_checkpoint(tmp_path, uninterrupted, capsys):
    proc = start(tmp_path, 500)
    wait_for_checkpoint(tmp_path, 1000, proc)
    time.sleep(0.1)  # into the steps after the checkpoint
    proc.kill()
    proc.communicate()
    info = describe(str(tmp_path / "box.h5.part"))
    assert "status:     interrupted" in info
    command = re.search(r"continue:   (.*) \(checkpoint at step \d+\)", info)[1]
    assert continued_equals(command, tmp_path, uninterrupted, capsys) % 500 == 0
