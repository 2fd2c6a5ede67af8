"""Scenes and studies are found from the sources (warpsph.discovery): the index names what each
module defines, and a run imports only its own scene's module."""

import subprocess
import sys

from warpsph.discovery import index
from warpsph.scenarios import SCENARIOS
from warpsph.studies import all_studies


def test_the_index_names_every_scene_and_study_where_it_is_defined():
    assert index("warpsph.scenarios", "Scenario") == {name: s.setup.__module__ if s.setup else s.runner.__module__
                                                       for name, s in SCENARIOS.items()}
    studies = {name: s for name, s in all_studies().items() if name != "work-folder-test"}
    assert set(index("warpsph.studies", "register")) == set(studies)


def test_a_scene_and_a_study_import_only_their_own_modules():
    code = ("import sys; from warpsph.scenarios import get_scenario; from warpsph.studies import get_study; "
            "get_scenario('cavity'); get_study('cavity'); "
            "print(*sorted(m for m in sys.modules if m.startswith(('warpsph.scenarios.', 'warpsph.studies.'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["warpsph.scenarios.cavity", "warpsph.scenarios.taylor_couette", "warpsph.studies.motion",
                         "warpsph.studies.registry"]
