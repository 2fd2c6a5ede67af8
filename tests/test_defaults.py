"""Every scenario's default run, as a user starts it (``warpsph run NAME --out DIR`` on the CPU),
prints its check against its own reference, and passes; where a scene's output holds more to test,
the same run's file is tested here too (``OUTPUT``), not run again elsewhere."""

import h5py
import pytest

from warpsph.cli import main
from warpsph.scenarios import SCENARIOS


def cylinder_array_drag_and_the_force_on_the_body(f):
    # 20 per diameter to t = 6000 s at Mach 0.05 (its check: K = 30.47 against Sangani and Acrivos's
    # 30.30, +0.58%): U steady to 8.4e-4 over the last tenth, the force on the cylinder 0.9984 rho F
    # (L^2 - pi a^2) (the masses follow the lattice's number density), the particles' porosity 0.084%
    # below the geometric one
    r = f["results"]
    assert abs(r["U_change_last_tenth"][()]) < 1e-3 and abs(r["drag_over_rho_F_V"][()] - 1) < 0.01
    force = f["observables/bodies/force"]
    assert force["value"].shape == (21, 1, 3) and force.attrs["bodies"] == '["cylinder"]'
    assert abs(f["parameters"].attrs["porosity"] / f["parameters"].attrs["geometric_porosity"] - 1) < 2e-3


def giant_fluctuations_check_fails_at_other_temperatures(f):
    # the default's spectrum against the theory at kB T x 2 and x 1/2 (the ratio's mean moves by 1/2
    # and by 1, several of its standard errors): the check that passes at kB T fails at both
    from warpsph.params import resolve

    scene = SCENARIOS["giant_fluctuations"]
    for factor in (2.0, 0.5):
        p = resolve(scene.params, {"kT": factor * scene.params["kT"].default})
        assert not any(c.passed for c in scene.check(p, scene.analyse(p, f)))


OUTPUT = {"cylinder_array": cylinder_array_drag_and_the_force_on_the_body,
          "giant_fluctuations": giant_fluctuations_check_fails_at_other_temperatures}


def test_every_scenario_checks_its_result():
    assert [name for name, s in SCENARIOS.items() if s.check is None] == []


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_default_run_passes_its_check(name, tmp_path, capsys):
    assert main(["run", name, "--out", str(tmp_path), "--device", "cpu", "--quiet"]) == 0
    out = capsys.readouterr().out
    checks = [line for line in out.splitlines() if line.startswith("check: ")]
    assert checks and all(line.endswith(" PASS") for line in checks), out
    if name in OUTPUT:
        with h5py.File(tmp_path / f"{name}.h5") as f:
            OUTPUT[name](f)
