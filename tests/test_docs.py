"""Every table of measured numbers in the README is made from the stored results, and every stored
result names the commit, the date, the device model and the parameters it ran with."""

import glob
import json
import os

import pytest

from warpsph.studies import STUDIES
from warpsph.studies.readme import BLOCK, MAKERS, update

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_readme_tables_match_the_stored_results():
    with open(os.path.join(ROOT, "README.md")) as f:
        text = f.read()
    names = [m.group("name") for m in BLOCK.finditer(text)]
    assert sorted(names) == sorted(MAKERS)  # each table once
    regenerated = update(text, ROOT)
    stale = [m.group("name") for m, n in zip(BLOCK.finditer(text), BLOCK.finditer(regenerated))
             if m.group("body") != n.group("body")]
    assert not stale, f"README tables {stale} differ from their results: run `warpsph readme`"


STUDY_FILES = sorted(glob.glob(os.path.join(ROOT, "docs", "figures", "*.json")))


@pytest.mark.parametrize("path", STUDY_FILES, ids=os.path.basename)
def test_every_study_result_records_where_it_comes_from(path):
    with open(path) as f:
        table = json.load(f)
    study = os.path.basename(path).rsplit(".", 2)[0]
    assert study in STUDIES and table["study"] == study
    for key in ("commit", "date", "device", "device_name", "parameters"):
        assert table.get(key) not in (None, "", "unknown"), key


def test_every_comparison_result_records_where_it_comes_from():
    files = sorted(glob.glob(os.path.join(ROOT, "bench", "results", "*.json")))
    assert files
    for path in files:
        with open(path) as f:
            table = json.load(f)
        assert table.get("date"), path
        commits = [table.get(k) for k in ("this", "against", "baseline", "gpu_commit", "cpu_commit", "commit") if k in table]
        devices = [table.get(k) for k in ("device", "gpu", "cpu") if k in table]
        assert commits and all(c and c != "unknown" for c in commits), path
        assert devices and all(devices), path
