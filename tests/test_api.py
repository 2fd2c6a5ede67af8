"""The Python API as the README shows it: a scene of one's own, and ``run`` by a scenario's name."""

import os
import re
import runpy

from warpsph.cli import main
from warpsph.params import read_toml
from warpsph.run import run

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def readme_example() -> str:
    """The python block of the README's section "A scene of your own"."""
    with open(os.path.join(ROOT, "README.md")) as f:
        text = f.read()
    section = text.split("## A scene of your own", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_scene_runs_passes_its_check_and_says_how_to_run_it_again(tmp_path, monkeypatch, capsys):
    script = tmp_path / "my_scene.py"
    script.write_text(readme_example())
    monkeypatch.chdir(tmp_path)
    result = runpy.run_path(str(script), run_name="__main__")["result"]
    assert result.checks and result.passed, [c.line() for c in result.checks]
    setup_file = os.path.join("runs", f"{os.path.basename(result.path)[:-3]}.toml")
    name, values, header = read_toml(setup_file)
    assert header["defined_in"] == str(script)
    capsys.readouterr()
    assert main(["run", setup_file]) == 2  # not a built-in scenario: it says where it was defined
    assert str(script) in capsys.readouterr().err


def test_run_takes_a_scenarios_name(tmp_path):
    result = run("poiseuille", {"n_across": 10, "t_out": (0.0225,)}, out_dir=str(tmp_path), device="cpu", quiet=True,
                 log=lambda *_: None)
    assert os.path.exists(result.path) and result.steps > 0


def test_numpy_scalars_are_parameters_like_python_numbers():
    import numpy as np

    from warpsph.params import resolve
    from warpsph.scenarios import get_scenario

    values = resolve(get_scenario("poiseuille").params, {"n_across": np.int64(20), "width": np.float32(2e-3),
                                                         "t_out": (np.float64(0.1), np.int64(1))})
    assert values["n_across"] == 20 and type(values["n_across"]) is int
    assert type(values["width"]) is float and values["t_out"] == (0.1, 1.0)
