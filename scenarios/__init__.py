"""Scenario modules (installed as ``warpsph.scenarios``): short set-ups to copy and adapt."""

from warpsph.scenarios.box import BOX
from warpsph.scenarios.channel import COUETTE, POISEUILLE

SCENARIOS = {s.name: s for s in (POISEUILLE, COUETTE, BOX)}


def get_scenario(name: str):
    """The scenario called ``name``; a clear error lists the ones there are."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(f"unknown scenario {name!r}; available: {', '.join(sorted(SCENARIOS))}") from None
