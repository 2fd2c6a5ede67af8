"""Scenario modules (installed as ``warpsph.scenarios``): short set-ups to copy and adapt.

A module defines its scenes as ``NAME = Scenario("name", ...)``; ``get_scenario`` imports only the
module of the scene asked for (warpsph.discovery), ``SCENARIOS`` imports them all.
"""

from warpsph.discovery import import_all, import_defining
from warpsph.scenario import Scenario


def _scenes(module) -> dict:
    return {v.name: v for v in vars(module).values() if isinstance(v, Scenario)}


def get_scenario(name: str):
    """The scenario called ``name``; a clear error lists the ones there are."""
    return _scenes(import_defining(__name__, "Scenario", name, "scenario"))[name]


def __getattr__(attribute: str):
    """``SCENARIOS``: {name: Scenario} of every scene (each module imported)."""
    if attribute != "SCENARIOS":
        raise AttributeError(f"module {__name__!r} has no attribute {attribute!r}")
    return {name: scene for module in import_all(__name__, "Scenario") for name, scene in _scenes(module).items()}
