"""Diagnostics of a solver's state: its faults named (a particle, a body), the stress of the fluid particles (Irving-Kirkwood) and the
force and torque on each body of the model's boundary (warpsph.terms.Boundary), from the
passes of its kernels at the current state."""

import numpy as np
import warp as wp

from warpsph.engine import PairSums
from warpsph.kernels.integrate import FAULT_LEFT_DOMAIN, FAULT_NAMES


class InstabilityError(RuntimeError):
    """A run broke a stability criterion; the message names it, the step and the particle."""


class Diagnostics:
    """The diagnostics of ``warpsph.solver.Solver`` (its base): the faults its kernels recorded,
    named; the stress and the forces on bodies, from its stress and solid-force passes."""

    def check(self):
        """Raise ``InstabilityError`` if a kernel (on any rank) recorded a fault since the start."""
        faults = self.decomposition.faults(self.control.fault.numpy())
        bad = np.nonzero(faults[:, 0])[0]
        if len(bad):
            _, step, pid, code, index = faults[bad[0]]
            if self.member is not None:
                k = int(self.member.numpy()[index])
                pid = f"{pid} of member {k} (seed {self.model.seeds[k]})"
            boundary = self.model.boundary
            if code == FAULT_LEFT_DOMAIN and boundary is not None:
                host = self.decomposition.gather(self, ["pid", "body"])
                body = host["body"][host["pid"] == pid][0] if host is not None else -1
                if body >= 0:
                    raise InstabilityError(f"unstable at step {step}: body {boundary.body_name(body)!r} left the "
                                           "domain along a non-periodic axis")
            raise InstabilityError(f"unstable at step {step}: particle {pid}: {FAULT_NAMES[code]}")

    def stress_parts(self) -> tuple:
        """Per particle, each (count, dim): the diagonals of the kinetic stress m (v - v_bar) (v - v_bar)
        [J], v_bar the fluid's mean velocity (its member's, in a batched ensemble), and of the virial
        (1/2) sum_j r_ij (x) F_ij [J], and the force sum_j F_ij [N]: over the terms' pair forces F_ij
        with a virial (pressure, pairwise) between fluid particles, all zero on solid particles."""
        s, dim = self.state, self.model.fluid.dim
        out = wp.zeros(s.count, dtype=PairSums, device=self.device)
        self._launch(self.kernels.virial, neighbours=True, out=out)
        kept = out.numpy()
        v = s.v.numpy().astype(np.float64)[:, :dim]
        mass = np.where(self.model.fluid.solid()[s.phase.numpy()] == 0, s.mass.numpy().astype(np.float64), 0.0)
        member = self.member.numpy() if self.member is not None else np.zeros(s.count, dtype=np.int32)
        momentum = np.stack([np.bincount(member, mass * v[:, a]) for a in range(dim)], axis=1)
        v_bar = momentum / np.bincount(member, mass)[:, None]
        kinetic = mass[:, None] * (v - v_bar[member]) ** 2
        return kinetic, kept["virial"].astype(np.float64)[:, :dim], kept["force"].astype(np.float64)[:, :dim]

    def particle_stress(self) -> np.ndarray:
        """Per fluid particle, the diagonal of the stress (Irving-Kirkwood; the seed's Hardy stress
        T_(c) + T_(int)): the kinetic part and the virial of ``stress_parts`` [J]; divided by a volume,
        a pressure."""
        kinetic, virial, _ = self.stress_parts()
        return kinetic + virial

    def body_forces(self) -> list | None:
        """The force [N] and torque [N m] the fluid exerts on each body (a model with a boundary), from the
        pair forces of the last step's force pass (its noise included) at the current state: per
        member (one for a run alone), {"force": (bodies, 3), "torque": (bodies, 3)}, the torque
        about the centroid of the body's particles (minimum images about its first particle).
        None on ranks other than 0."""
        bodies = len(self.model.boundary.bodies)
        dt, step = self._clock
        self.set_clock(dt or 0.0, (step or 0) - 1)
        self._launch(self.kernels.solid_force, neighbours=True)
        self.set_clock(dt or 0.0, step or 0)
        host = self.decomposition.gather(self, ["pid", "x", "body", "solid_force"] + (["member"] if self.member is not None else []))
        if host is None:
            return None
        member = host.get("member", np.zeros(len(host["pid"]), dtype=np.int32))
        period = np.where(self.domain.periodic, np.asarray(self.domain.hi) - np.asarray(self.domain.lo), 0.0)
        out = []
        for k in range(self.model.members):
            force, torque = np.zeros((bodies, 3)), np.zeros((bodies, 3))
            for b in range(bodies):
                mine = (host["body"] == b) & (member == k)
                if not mine.any():
                    continue
                x, f = host["x"][mine].astype(np.float64), host["solid_force"][mine].astype(np.float64)
                r = x - x[0]
                r -= np.where(period > 0, np.round(r / np.where(period > 0, period, 1.0)) * period, 0.0)
                force[b] = f.sum(axis=0)
                torque[b] = np.cross(r - r.mean(axis=0), f).sum(axis=0)
            out.append({"force": force, "torque": torque})
        return out

    def pressure_tensor(self) -> np.ndarray:
        """Diagonal of the virial pressure tensor of the fluid [Pa]: the sum of ``particle_stress``
        over the box volume V (area in 2D)."""
        length = np.asarray(self.domain.hi) - np.asarray(self.domain.lo)
        volume = float(np.prod(length[:self.model.fluid.dim]))
        return self.particle_stress().sum(axis=0) / volume

