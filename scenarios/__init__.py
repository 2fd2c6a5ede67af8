"""Scenario modules (installed as ``warpsph.scenarios``): short set-ups to copy and adapt."""

from warpsph.scenarios.box import BOX_SCENARIO
from warpsph.scenarios.cavity import CAVITY
from warpsph.scenarios.channel import COUETTE, POISEUILLE, THERMAL_CHANNEL
from warpsph.scenarios.fluctuations import CONCENTRATION_BOX, THERMAL_BOX
from warpsph.scenarios.multiphase import DROP, LAYERS, SLAB, WALL_DROP
from warpsph.scenarios.nonlocal_diffusion import NONLOCAL_DIFFUSION
from warpsph.scenarios.rayleigh_taylor import RAYLEIGH_TAYLOR
from warpsph.scenarios.porous import CYLINDER_ARRAY, DISC_PACK, SPHERE_ARRAY
from warpsph.scenarios.taylor_couette import TAYLOR_COUETTE
from warpsph.scenarios.taylor_green import TAYLOR_GREEN

SCENARIOS = {s.name: s for s in (POISEUILLE, COUETTE, BOX_SCENARIO, THERMAL_BOX, CONCENTRATION_BOX,
                                   NONLOCAL_DIFFUSION, SLAB, DROP, WALL_DROP, LAYERS, CYLINDER_ARRAY, SPHERE_ARRAY,
                                   DISC_PACK, THERMAL_CHANNEL, TAYLOR_GREEN, CAVITY, TAYLOR_COUETTE, RAYLEIGH_TAYLOR)}


def get_scenario(name: str):
    """The scenario called ``name``; a clear error lists the ones there are."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(f"unknown scenario {name!r}; available: {', '.join(sorted(SCENARIOS))}") from None
