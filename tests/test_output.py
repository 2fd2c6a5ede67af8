"""Results people can look at: rendered frames, the XDMF sidecar, `warpsph info`, the frames a
scene stores, bad input."""

import functools
import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from warpsph.cli import main
from warpsph.info import describe
from warpsph.render import RenderError, render
from warpsph.params import ParameterError, resolve
from warpsph.progress import Progress
from warpsph.run import run, stored_fields
from warpsph.scenarios import get_scenario

QUIET = {"device": "cpu", "quiet": True, "log": lambda *_: None}


@pytest.fixture(scope="module")
def channel_run(tmp_path_factory):
    # start-up Poiseuille flow, 20 across, frames at t = 0, 0.05, 0.1, 0.2 s: at rest in the first,
    # fastest at the centre in the last
    out = tmp_path_factory.mktemp("run")
    return run(get_scenario("poiseuille"), {"n_across": "20", "t_out": "0.05,0.1,0.2"}, out_dir=str(out), **QUIET)


def read_frames(files) -> np.ndarray:
    """The frames of a movie, or of a list of PNG files, as RGB (frame, row, column, channel)."""
    import imageio.v3 as iio

    frames = np.stack([iio.imread(f) for f in files]) if len(files) > 1 else iio.imread(files[0], index=None)
    return frames[..., :3].astype(np.int16)


# PNG and GIF frames keep the colours (measured within 0.8 of the colormap's at the channel's
# centre); MP4 (H.264, 4:2:0) shifts them by up to 4.3. A value 3% of the colour range off moves
# the colour by 7 or more in some channel of viridis (the run's 43% and 72% frames)
@pytest.mark.parametrize("name, tolerance", [("frames", 2), ("m.gif", 2), ("m.mp4", 8)])
def test_rendered_frames_show_the_flow_in_the_colormaps_colours(channel_run, tmp_path, name, tolerance):
    import matplotlib

    frames = read_frames(render(channel_run.path, str(tmp_path / name), size=(320, 240)))
    assert frames.shape == (4, 240, 320, 3)  # every stored frame, at the size asked for
    with h5py.File(channel_run.path) as f:
        g = f["particles/all"]
        fluid = g["species/value"][0] == 0
        speed = np.linalg.norm(g["velocity/value"][:, fluid], axis=2)
        y = g["position/value"][0, fluid, 1]
    # the colour bar spans the fluid's speeds over all frames; the image's centre is the channel's
    # (the view is centred on the particles), where the two middle rows (y = L/2 -+ dx/2) are within
    # 0.3% of each other: their mean speed, as a fraction of the bar, gives the colour
    lo, hi = speed.min(), speed.max()
    centre = np.abs(y - 5e-4) < 5e-5
    value = (speed[:, centre].mean(axis=1) - lo) / (hi - lo)
    assert value[0] == 0.0 and value[-1] > 0.999 and 0.3 < value[1] < value[2] < 0.9  # at rest; fastest
    viridis = matplotlib.colormaps["viridis"]
    for k, frame in enumerate(frames):
        expected = np.array(viridis(value[k])[:3]) * 255
        patch = frame[112:128, 140:180]  # 16 x 40 pixels about the centre, filled by the middle rows
        deviation = np.abs(patch - expected).max()
        assert deviation <= tolerance, f"frame {k}: {value[k]:.3f} of the bar is {expected.round()}; " \
                                       f"the centre's colours are up to {deviation:.1f} off"
        # the walls at the top and bottom edges (clear of the time label) are solid: grey
        assert np.abs(frame[0:4, 180:195] - 128).max() <= tolerance
        assert np.abs(frame[228:240, 130:190] - 128).max() <= tolerance
    # the time label (over the top wall, which does not move) changes from frame to frame
    for a, b in zip(frames, frames[1:]):
        assert np.abs(a[:30, :200] - b[:30, :200]).sum() > 1000


def test_xdmf_opens_in_vtk_with_every_field(channel_run):
    import vtk

    reader = vtk.vtkXdmfReader()
    reader.SetFileName(channel_run.path[:-3] + ".xdmf")
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    assert np.allclose(times, [0.0, 0.05, 0.1, 0.2])
    with h5py.File(channel_run.path) as f:
        v_last = f["particles/all/velocity/value"][-1]
        stored = {k for k, g in f["particles/all"].items() if isinstance(g, h5py.Group) and "value" in g} - {"position"}
    assert {"velocity", "density", "pressure", "number_density", "species", "id"} <= stored  # a channel has no solute
    n = len(v_last)
    for t in times:
        reader.UpdateTimeStep(t)
        grid = reader.GetOutputDataObject(0)
        assert grid.GetNumberOfPoints() == n
        data = grid.GetPointData()
        names = {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}
        assert names == stored
    vtk_v = np.array([data.GetArray("velocity").GetTuple(i)[:2] for i in range(n)])
    assert np.allclose(vtk_v, v_last)  # the last frame's values, particle by particle


@pytest.mark.slow
def test_info_of_a_run_killed_mid_way_names_its_checkpoint(tmp_path):
    cmd = [sys.executable, "-P", "-m", "warpsph.cli", "run", "poiseuille", "--device", "cpu", "--out", str(tmp_path),
           "--set", "n_across=40", "--set", "mach=0.2", "--checkpoint-every", "200", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    part = tmp_path / "poiseuille.h5.part"
    ckpt = tmp_path / "poiseuille.checkpoint.h5"  # whole at every moment: written, then renamed
    deadline = time.time() + 300
    try:
        while time.time() < deadline:
            time.sleep(0.5)
            if ckpt.exists():
                with h5py.File(ckpt, "r") as f:
                    if f.attrs["step"] >= 200:
                        break
        else:
            pytest.fail("no checkpoint within 300 s")
        time.sleep(0.5)  # the run file's status is set just after the checkpoint is renamed
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    text = describe(str(part))
    assert "status:     interrupted" in text
    # the command it gives sets what differs from the defaults (n_across = 40 is the default)
    assert f"warpsph run poiseuille --set mach=0.2 --restart {tmp_path / 'poiseuille.checkpoint.h5'}" in text
    assert "checkpoint at step" in text and not (tmp_path / "poiseuille.h5").exists()
    command = next(line for line in text.splitlines() if line.startswith("continue:")).split()[2:]
    command = command[:command.index("(checkpoint")] + ["--out", str(tmp_path), "--device", "cpu", "--quiet"]
    assert main(command) == 0  # and it does continue to the end
    assert "status:     complete" in describe(str(tmp_path / "poiseuille.h5"))


def test_bad_render_input(channel_run, tmp_path, capsys):
    with pytest.raises(RenderError, match="no such file"):
        render(str(tmp_path / "missing.h5"), str(tmp_path / "f"))
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = 1
    with pytest.raises(RenderError, match="not an H5MD particle file"):
        render(str(plain), str(tmp_path / "f"))
    (tmp_path / "text.h5").write_text("hello")
    with pytest.raises(RenderError, match="not an HDF5 file"):
        render(str(tmp_path / "text.h5"), str(tmp_path / "f"))
    with pytest.raises(RenderError, match=r"--color 'vorticity' is not a field; allowed: velocity, density"):
        render(channel_run.path, str(tmp_path / "f"), color="vorticity")
    with pytest.raises(RenderError, match=r"--frames '2:9' is outside the run: it has frames 0 to 3"):
        render(channel_run.path, str(tmp_path / "f"), frames="2:9")
    assert main(["render", channel_run.path, "--size", "big"]) == 2
    assert "--size 'big': expected WIDTHxHEIGHT" in capsys.readouterr().err


def test_mdanalysis_opens_a_3d_run(tmp_path):
    # H5MD 1.1 as MDAnalysis (2.11) reads it: units on the value and time datasets, the box edges
    # as a time series, the scenario's results outside /observables. Its reader knows no SI metre
    # (lengths only in A, nm, pm or fm), so the test registers it, as a user would, and reads raw
    mda_h5md = pytest.importorskip("MDAnalysis.coordinates.H5MD", reason="MDAnalysis is not installed "
                                   "(pip install MDAnalysis, in the test extras)")
    res = run(get_scenario("poiseuille"), {"dim": "3", "n_across": "6", "t_out": "0.05,0.1"}, out_dir=str(tmp_path),
              **QUIET)
    mda_h5md.H5MDReader._unit_translation["length"].setdefault("m", "m")
    reader = mda_h5md.H5MDReader(res.path, convert_units=False)
    with h5py.File(res.path) as f:
        g = f["particles/all"]
        assert g["position/value"].attrs["unit"] == "m" and g["velocity/value"].attrs["unit"] == "m s-1"
        assert g["density/value"].attrs["unit"] == "kg m-3" and g["pressure/value"].attrs["unit"] == "N m-2"
        assert g["velocity/time"].attrs["unit"] == "s"
        assert reader.n_frames == len(g["position/time"]) == 3 and reader.n_atoms == g["position/value"].shape[1]
        for k, ts in enumerate(reader):
            assert np.array_equal(ts.positions, g["position/value"][k]) and np.array_equal(ts.velocities,
                                                                                             g["velocity/value"][k])
            assert np.allclose(ts.dimensions[:3], g["box/edges/value"][k]) and ts.time == g["position/time"][k]
    assert reader.units == {"time": "s", "length": "m", "velocity": "m/s", "force": None}


def test_no_warp_module_lines_without_verbose(tmp_path):
    base = [sys.executable, "-P", "-m", "warpsph.cli", "run", "poiseuille", "--device", "cpu", "--quiet",
            "--set", "n_across=20", "--set", "t_out=0.01"]
    quiet = subprocess.run(base + ["--out", str(tmp_path / "a")], capture_output=True, text=True)
    verbose = subprocess.run(base + ["--out", str(tmp_path / "b"), "--verbose"], capture_output=True, text=True)
    assert quiet.returncode == 0 and verbose.returncode == 0, quiet.stderr + verbose.stderr
    assert "Module " not in quiet.stdout + quiet.stderr
    assert "Module warpsph_model_" in verbose.stdout + verbose.stderr  # the model's kernels, loaded or compiled


def test_a_run_set_up_from_its_own_toml_file_gives_the_same_result(tmp_path, capsys):
    first = run(get_scenario("couette"), {"n_across": "20", "t_out": "0.01,0.02", "mach": "0.2"},
                out_dir=str(tmp_path / "a"), **QUIET)
    toml = tmp_path / "a" / "couette.toml"
    text = toml.read_text()
    assert 'scenario = "couette"' in text and "mach = 0.2" in text and "t_out = [0.01, 0.02]" in text
    assert main(["run", str(toml), "--out", str(tmp_path / "b"), "--device", "cpu", "--quiet"]) == 0
    with h5py.File(first.path) as f, h5py.File(tmp_path / "b" / "couette.h5") as g:
        assert np.array_equal(f["particles/all/velocity/value"][:], g["particles/all/velocity/value"][:])
        assert f["parameters"].attrs["json"] == g["parameters"].attrs["json"]
    (tmp_path / "bad.toml").write_text('scenario = "couette"\n[parameters]\nn_across = "many"\n')
    assert main(["run", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "c")]) == 2
    assert "parameter 'n_across': cannot read 'many' as int" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()  # refused before any work


def fake_clock(times):
    """A wall clock that reads ``times`` [s], one per call."""
    readings = iter(times)
    return lambda: next(readings)


def test_the_progress_estimate_leaves_out_the_compilation_before_the_first_chunk(capsys):
    # 1000 steps of 300 particles on a clock that reads 0 at the start, 40 s (compilation) at the
    # end of the first chunk (step 50), then 25 steps/s: the run ends at 40 + 950 / 25 = 78 s. Not
    # on a terminal a line comes at most every 10 s, and one that is forced at once
    progress = Progress(1000, 300, quiet=False, clock=fake_clock([0.0, 40.0, 42.0, 50.0, 52.0]))
    progress(50, 0.1)  # the reference: no line
    progress(100, 0.2)  # 2 s after it: no line
    progress(300, 0.6)  # 250 steps in 10 s: 25 steps/s, 700 steps left
    progress(350, 0.7, force=True)  # 300 steps in 12 s
    progress.done()
    lines = capsys.readouterr().err.splitlines()
    assert lines == ["step 300/1000  t = 0.6 s  7.5e+03 particle-steps/s  50 s elapsed, 28 s left",
                     "step 350/1000  t = 0.7 s  7.5e+03 particle-steps/s  52 s elapsed, 26 s left"]
    elapsed, left = (float(w) for w in re.findall(r"(\d+) s (?:elapsed|left)", lines[0]))
    assert elapsed + left == 78.0  # the whole run, compilation included
    quiet = Progress(1000, 300, quiet=True, clock=fake_clock([0.0, 40.0, 50.0, 60.0]))
    quiet(50, 0.1), quiet(300, 0.6), quiet(350, 0.7, force=True)
    quiet.done()
    assert capsys.readouterr().err == ""


def test_progress_on_a_terminal_rewrites_one_line_every_half_second(capsys):
    progress = Progress(200, 10, quiet=False, clock=fake_clock([0.0, 1.0, 1.4, 1.5, 2.0]))
    progress.tty = True  # as on a terminal (pytest captures stderr)
    progress(20, 0.0)
    progress(40, 0.0)  # 0.4 s later: no line
    progress(45, 0.0)  # 25 steps in 0.5 s
    progress(80, 0.0)  # 60 steps in 1 s, 0.5 s after the line before
    progress.done()
    assert capsys.readouterr().err == ("\rstep 45/200  t = 0 s  500 particle-steps/s  2 s elapsed, 3 s left"
                                       "\rstep 80/200  t = 0 s  600 particle-steps/s  2 s elapsed, 2 s left\n")


def test_a_run_reports_its_progress_from_its_steps_and_particles(tmp_path, capsys, monkeypatch):
    # Poiseuille, 20 across to t = 0.02 s: 64 steps in chunks that end at steps 32 (an output), 50
    # (a fault check) and 64; on a clock that gains 10 s per reading the lines at steps 50 and 64
    # give 18 and 32 steps over 10 and 20 s of the run's particles
    monkeypatch.setattr("warpsph.run.Progress", functools.partial(Progress, clock=fake_clock(range(0, 1000, 10))))
    res = run(get_scenario("poiseuille"), {"n_across": "20", "t_out": "0.01,0.02"}, out_dir=str(tmp_path),
              device="cpu", log=lambda *_: None)
    n = len(res.final["x"])
    assert res.steps == 64 and capsys.readouterr().err.splitlines() == [
        f"step 50/64  t = 0.015625 s  {1.8 * n:.3g} particle-steps/s  20 s elapsed, 8 s left",
        f"step 64/64  t = 0.02 s  {1.6 * n:.3g} particle-steps/s  30 s elapsed, 0 s left"]


def test_a_scene_stores_the_frames_it_names_and_a_wrong_name_is_refused(tmp_path):
    res = run(get_scenario("taylor_green"), {"n_side": 8, "t_end": 0.01, "outputs": 1, "kernel": "quintic",
                                             "h_over_dx": 1.0}, out_dir=str(tmp_path), **QUIET)
    with h5py.File(res.path) as f:
        stored = {name for name in f["particles/all"] if "value" in f["particles/all"][name]}
    assert stored == {"position", "velocity", "species"}
    setup = get_scenario("taylor_green").setup
    model = setup(resolve(get_scenario("taylor_green").params, {"n_side": 8})).model
    with pytest.raises(ParameterError, match=r"\['speed'\] are not output fields of the model; allowed are position, "):
        stored_fields(model, ("position", "speed"))
    with pytest.raises(ParameterError, match=r"frame_fields \['velocity'\]: allowed are .* position among them"):
        stored_fields(model, ("velocity",))
