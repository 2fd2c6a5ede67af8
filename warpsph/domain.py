"""The box of a run: its corners [m] and which axes are periodic (host side)."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Domain:
    """Box corners ``lo`` and ``hi`` [m] (three each; a 2D box has lo[2] = hi[2] = 0) and which
    axes are ``periodic``."""

    lo: tuple
    hi: tuple
    periodic: tuple
