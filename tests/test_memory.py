"""The memory estimate (warpsph.memory) against the measured peak of runs that fit, and the refusal
of one that does not, before any allocation (issue #41, point 4)."""

import json
import subprocess
import sys
import time

import pytest

import warpsph.memory
from warpsph.cli import main

# the peak resident memory of a run of a 3D box on the CPU over the process's before the run: VmHWM,
# the high-water mark of this process's memory (ru_maxrss would start from the parent's at the fork)
PEAK = """
import json, os, sys
import warp as wp
wp.config.quiet = True
wp.init()
from warpsph.params import resolve
from warpsph.run import memory_estimate, run
from warpsph.scenarios import get_scenario

def status(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith(key + ":"))

box, overrides = get_scenario("box"), {"dim": 3, "n_side": int(sys.argv[1]), "t_out": (0.02, 0.04, 0.06, 0.08, 0.1)}
before = status("VmRSS")
run(box, overrides, out_dir=sys.argv[2], device="cpu", quiet=True, log=lambda *_: None)
peak = status("VmHWM") - before
estimate = memory_estimate(box.setup(resolve(box.params, overrides)), "lists").need(cpu=True)[0]
print(json.dumps({"peak": peak, "estimate": estimate}))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_estimate_is_within_20_percent_of_the_measured_peak(tmp_path):
    for n in (30, 40, 50):
        done = subprocess.run([sys.executable, "-P", "-c", PEAK, str(n), str(tmp_path / str(n))], capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
        m = json.loads(done.stdout.splitlines()[-1])
        print(f"\n3D box of {n ** 3} particles, 6 frames: estimate {m['estimate'] / 1e6:.1f} MB, measured peak "
              f"{m['peak'] / 1e6:.1f} MB, ratio {m['estimate'] / m['peak']:.3f}")
        assert abs(m["estimate"] / m["peak"] - 1) < 0.2


def test_a_run_that_does_not_fit_is_refused_before_allocating(tmp_path, capsys, monkeypatch):
    """2.7e7 particles (about 32 GB) against 10 GB free: refused within 5 s, naming the estimate and
    the free memory, before its set-up is made."""
    monkeypatch.setattr(warpsph.memory, "free_memory", lambda device: (10e9, 10e9))
    t0 = time.perf_counter()
    status = main(["run", "box", "--set", "dim=3", "--set", "n_side=300", "--device", "cpu", "--out",
                   str(tmp_path / "out")])
    seconds = time.perf_counter() - t0
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and seconds < 5 and len(err) == 1, (status, seconds, err)
    assert ("warpsph: error: box with dim = 3, n_side = 300: 2.7e+07 particles need about" in err[0]
            and "on cpu, which has 10 GB free" in err[0] and "lists" in err[0]), err[0]
    assert not (tmp_path / "out").exists()
