"""Physical terms: each one module, each declared once (the declarations: warpsph.terms.base).

Importing the package registers warpsph's terms; a term of one's own imports ``Term``,
``register`` and the rest from here, as theirs do from warpsph.terms.base.
"""

from warpsph.terms.base import (BODY, ORDER, SOLID_FORCE, STAGE_KINDS, TERMS, At, Boundary, Field,  # noqa: F401
                                Hooks, Stage, Term, no_reaction, ordered, register)
from warpsph.terms import (pairwise, pressure, continuity, viscosity, walls, random_stress, diffusion,  # noqa: F401 (they register)
                           random_flux, body_force, transport_velocity, shifting, density_diffusion)
