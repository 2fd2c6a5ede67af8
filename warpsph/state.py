"""Particle state: structure-of-arrays ``wp.array``s, one entry per particle (fluid and solid).

Positions are float32 vec3 in every dimension (2D runs keep z = 0). ``pid`` is a persistent
particle id kept through any reordering; random numbers are keyed by it. ``phase`` indexes the
model's phase table (``phase_solid`` says which phases are solid walls). Solid particles carry
the wall plane they belong to: ``wall_normal`` (unit, pointing into the fluid) and
``wall_depth`` (distance below the wall surface [m]).
"""

from dataclasses import dataclass, fields

import numpy as np
import warp as wp

# name -> (warp dtype, numpy dtype, components): the fields that define a state (checkpointed)
PRIMARY = {
    "x": (wp.vec3, np.float32, 3),  # position [m]
    "v": (wp.vec3, np.float32, 3),  # velocity [m/s]
    "v_carry": (wp.vec3, np.float32, 3),  # rounding error of v, for compensated summation [m/s]
    "a": (wp.vec3, np.float32, 3),  # acceleration at the last force evaluation [m/s^2]
    "mass": (float, np.float32, 1),  # [kg]
    "phase": (wp.int32, np.int32, 1),
    "pid": (wp.int32, np.int32, 1),
    "wall_normal": (wp.vec3, np.float32, 3),
    "wall_depth": (float, np.float32, 1),  # [m]
    "conc": (float, np.float32, 1),  # solute mass fraction C
    "x_built": (wp.vec3, np.float32, 3),  # positions at the last Verlet-list build [m]
    "n": (float, np.float32, 1),  # number density [1/m^d] (a state with the continuity equation)
}
# derived each step from the primary fields
DERIVED = {
    "rho": (float, np.float32, 1),  # density [kg/m^d]
    "p": (float, np.float32, 1),  # pressure [Pa]
    "dcdt": (float, np.float32, 1),  # dC/dt [1/s]
    "dndt": (float, np.float32, 1),  # dn/dt [1/(m^d s)] (continuity equation)
}


@dataclass
class ParticleState:
    """Particle arrays on one device."""

    x: wp.array
    v: wp.array
    v_carry: wp.array
    a: wp.array
    mass: wp.array
    phase: wp.array
    pid: wp.array
    wall_normal: wp.array
    wall_depth: wp.array
    conc: wp.array
    x_built: wp.array
    n: wp.array
    rho: wp.array
    p: wp.array
    dcdt: wp.array
    dndt: wp.array

    @property
    def count(self) -> int:
        return self.x.shape[0]

    @classmethod
    def from_numpy(cls, arrays: dict, device) -> "ParticleState":
        """Build a state from host arrays; missing primary fields default to zero, pid to 0..N-1."""
        count = len(arrays["x"])
        values = {}
        for name, (wtype, ntype, comps) in {**PRIMARY, **DERIVED}.items():
            shape = (count, comps) if comps > 1 else (count,)
            if name in arrays:
                host = np.ascontiguousarray(np.asarray(arrays[name], dtype=ntype).reshape(shape))
            elif name == "pid":
                host = np.arange(count, dtype=np.int32)
            else:
                host = np.zeros(shape, dtype=ntype)
            values[name] = wp.array(host, dtype=wtype, device=device)
        return cls(**values)

    def to_numpy(self, names=None) -> dict:
        """Host copies of the named fields (all by default)."""
        names = names or [f.name for f in fields(self)]
        return {name: getattr(self, name).numpy() for name in names}
