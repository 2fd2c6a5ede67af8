"""The README is a front door and the docs hold the measured numbers: every table of them is made
from the stored results, each row the newest of its check on its device class (the older ones on
the history page), flagged when the code behind it has changed; every stored result names the
commit, the date, the device model and the parameters it ran with."""

import glob
import json
import os
import re
import shutil

import pytest

from warpsph import docs
from warpsph.provenance import blob_sha1
from warpsph.studies import get_study

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read(path: str) -> str:
    with open(path) as f:
        return f.read()


def test_the_readme_is_at_most_200_lines_and_2000_words():
    text = read(os.path.join(ROOT, "README.md"))
    assert len(text.splitlines()) <= 200
    assert len(text.split()) <= 2000


def test_every_docs_page_is_reachable_from_the_readme():
    seen, todo = set(), ["README.md"]
    while todo:
        page = todo.pop()
        if page in seen:
            continue
        seen.add(page)
        for link in re.findall(r"\]\(([^)#\s]+\.md)(?:#[^)]*)?\)", read(os.path.join(ROOT, page))):
            target = os.path.normpath(os.path.join(os.path.dirname(page), link))
            assert os.path.exists(os.path.join(ROOT, target)), f"{page} links to {link}, which is not there"
            todo.append(target)
    pages = {os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "docs", "*.md"))}
    assert pages and not pages - seen, f"not reachable from README.md: {sorted(pages - seen)}"


def test_every_page_matches_the_stored_results():
    assert docs.main(["--check", "--root", ROOT]) == 0, "run `warpsph docs`"


def test_every_table_is_on_one_page_and_every_study_result_in_a_table():
    made = docs.generate(ROOT)
    names = [m.group("name") for text in made.values() for m in docs.BLOCK.finditer(text)]
    assert sorted(names) == sorted([*docs.TABLES, "scenarios", "scenarios-brief"])
    tabled = {r.path for maker in docs.TABLES.values() for r in maker(ROOT).results}
    tabled |= {r.path for r in docs.scenario_table(ROOT).results}
    stored = {os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "docs", "figures", "*.json"))}
    assert not stored - tabled, f"study results on no page: {sorted(stored - tabled)}"


def rows_of(table: str) -> tuple:
    """(header, rows) of a markdown table."""
    lines = [line.strip("|").split(" | ") for line in table.strip().splitlines()]
    return [c.strip() for c in lines[0]], [[c.strip() for c in line] for line in lines[2:]]


def test_each_check_shows_one_current_result_per_device_class():
    for page, text in docs.generate(ROOT).items():
        if page == docs.HISTORY:
            continue
        for match in docs.BLOCK.finditer(text):
            header, rows = rows_of(match.group("body"))
            if "device" not in header:  # the README's scenarios: a verdict per device class at most
                for row in rows:
                    assert all(row[-1].count(f"{kind}:") <= 1 for kind in docs.CLASSES), row
                continue
            count = {}
            for row in rows:
                kind = row[header.index("device")].split()[0]
                assert kind in docs.CLASSES, row
                count[row[0], kind] = count.get((row[0], kind), 0) + 1
            assert rows and set(count.values()) == {1}, (page, match.group("name"),
                                                        [k for k, v in count.items() if v > 1])


def test_a_table_shows_every_result_once_its_current_rows_on_its_page_the_rest_in_the_history():
    for name, maker in docs.TABLES.items():
        table = maker(ROOT)
        shown = table.markdown().count("\n") - 2 + table.markdown(current=False).count("\n") - 2
        assert shown == sum(len(r.rows) for r in table.results), name


def box(commit: str, date: str, device: str, ns: float) -> dict:
    """A stored result of ``warpsph bench`` of one variant at one size."""
    return {"benchmark": "box", "commit": commit, "date": date, "device": device,
            "device_name": "NVIDIA H100 80GB HBM3" if device == "cuda:0" else "CPU",
            "parameters": {"dim": 3, "sizes": [1000], "steps": 10, "variants": ["reorder+graph"]},
            "rows": [{"variant": "reorder+graph", "particles": 1000, "ns_per_particle_step": ns,
                      "ns_between_builds": ns, "speedup": 2.0, "held_bytes_per_particle": 100.0,
                      "peak_bytes_per_particle": 0.0}]}


def write(path, table: dict):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(table, f)


def test_the_newest_result_of_a_device_class_is_current_and_the_older_go_to_the_history(tmp_path):
    write(tmp_path / "bench" / "results" / "bench_a.json", box("aaaaaaa", "2026-01-02T00:00:00", "cpu", 7.0))
    write(tmp_path / "bench" / "results" / "bench_b.json", box("bbbbbbb", "2026-01-01T00:00:00", "cpu", 8.0))
    write(tmp_path / "bench" / "results" / "bench_c.json", box("ccccccc", "2026-01-01T00:00:00", "cpu", 9.0))
    write(tmp_path / "bench" / "results" / "bench_d.json", box("ddddddd", "2025-12-01T00:00:00", "cuda:0", 1.0))
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text("<!-- results: speed-box -->\n<!-- /results: speed-box -->\n")
    assert docs.main(["--root", str(tmp_path)]) == 0
    _, rows = rows_of(docs.BLOCK.search((tmp_path / "README.md").read_text()).group("body"))
    assert [(r[4], r[5].split("(")[1][:7]) for r in rows] == [("CPU", "aaaaaaa"),
                                                               ("GPU (NVIDIA H100 80GB HBM3)", "ddddddd")]
    history = (tmp_path / "docs" / "history.md").read_text()
    assert "(ccccccc, " in history and "(bbbbbbb, " in history and history.index("ccccccc") < history.index("bbbbbbb")
    assert "aaaaaaa" not in history and "ddddddd" not in history


def test_the_check_fails_when_a_stored_result_or_the_code_behind_it_changes(tmp_path):
    module = tmp_path / "warpsph" / "solver.py"
    module.parent.mkdir()
    module.write_text("STEP = 1\n")
    table = json.loads(read(os.path.join(ROOT, "docs", "figures", "fdt-timestep.cpu.json")))
    result = tmp_path / "docs" / "figures" / "fdt-timestep.cpu.json"
    write(result, {**table, "code": {"warpsph/solver.py": blob_sha1(str(module))}})
    readme = tmp_path / "README.md"
    readme.write_text("# a page\n\n<!-- results: fluctuations -->\n<!-- /results: fluctuations -->\n")
    root = str(tmp_path)

    assert docs.main(["--check", "--root", root]) == 1  # the table is not made yet
    assert docs.main(["--root", root]) == 0
    assert docs.main(["--check", "--root", root]) == 0
    made = readme.read_text()
    assert "`warpsph validate fdt-timestep`" in made and docs.CODE_CHANGED not in made and docs.NOT_RECORDED not in made

    module.write_text("STEP = 2\n")  # the code behind the result changes
    assert docs.main(["--check", "--root", root]) == 1
    docs.main(["--root", root])
    assert docs.CODE_CHANGED in readme.read_text()
    module.write_text("STEP = 1\n")
    assert docs.main(["--check", "--root", root]) == 1
    docs.main(["--root", root])
    assert docs.CODE_CHANGED not in readme.read_text()

    write(result, {**table, "rows": table["rows"][:-1]})  # the stored result changes (and has no code record)
    assert docs.main(["--check", "--root", root]) == 1
    docs.main(["--root", root])
    assert docs.NOT_RECORDED in readme.read_text()
    shutil.rmtree(tmp_path / "docs" / "figures")
    assert docs.main(["--check", "--root", root]) == 1


STUDY_FILES = sorted(glob.glob(os.path.join(ROOT, "docs", "figures", "*.json")))


@pytest.mark.parametrize("path", STUDY_FILES, ids=os.path.basename)
def test_every_study_result_records_where_it_comes_from(path):
    table = json.loads(read(path))
    study = os.path.basename(path).rsplit(".", 2)[0]
    assert get_study(study).name == study and table["study"] == study
    for key in ("commit", "date", "device", "device_name", "parameters"):
        assert table.get(key) not in (None, "", "unknown"), key


def test_every_comparison_result_records_where_it_comes_from():
    files = sorted(glob.glob(os.path.join(ROOT, "bench", "results", "*.json")))
    assert files
    for path in files:
        table = json.loads(read(path))
        assert table.get("date"), path
        commits = [table.get(k) for k in ("this", "against", "baseline", "gpu_commit", "cpu_commit", "commit") if k in table]
        devices = [table.get(k) for k in ("device", "gpu", "cpu") if k in table]
        assert commits and all(c and c != "unknown" for c in commits), path
        assert devices and all(devices), path
