"""Every scenario's default run, as a user starts it (``warpsph run NAME --out DIR`` on the CPU),
prints its check against its own reference, and passes."""

import pytest

from warpsph.cli import main
from warpsph.scenarios import SCENARIOS


def test_every_scenario_checks_its_result():
    assert [name for name, s in SCENARIOS.items() if s.check is None] == []


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_default_run_passes_its_check(name, tmp_path, capsys):
    assert main(["run", name, "--out", str(tmp_path), "--device", "cpu", "--quiet"]) == 0
    out = capsys.readouterr().out
    checks = [line for line in out.splitlines() if line.startswith("check: ")]
    assert checks and all(line.endswith(" PASS") for line in checks), out
