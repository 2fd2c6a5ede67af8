"""Velocity Verlet (kick-drift-kick) time stepping of weakly compressible SPH.

One step: v += dt/2 a; x += dt v; n, rho, P by summation; a from pressure, viscosity, walls,
body force, pairwise forces and random stresses; v += dt/2 a; C += dt dC/dt. Both passes walk a
Verlet list from the HashGrid, rebuilt when a particle has moved a fifth of the skin (checked
every few steps, LAMMPS ``neigh_modify check yes``). The viscous force uses the half-step
velocity. The acceleration is part of the state, so a restart continues bit for bit.
"""

from dataclasses import dataclass, field, fields
import math

import numpy as np
import warp as wp

from warpsph.kernels import fluid
from warpsph.kernels.philox import seed_key
from warpsph.kernels.smoothing import get_kernel
from warpsph.neighbours import NeighbourGrid, VerletList, make_box
from warpsph.params import ParameterError
from warpsph.state import ParticleState

EOS = {"linear": fluid.EOS_LINEAR, "tait": fluid.EOS_TAIT}

# Stability limits (Morris et al. 1997, Monaghan 1992): dt <= C h / (c + v_max), 0.125 h^2 / nu,
# 0.25 sqrt(h / |g|).
CFL_ACOUSTIC = 0.25
CFL_VISCOUS = 0.125
CFL_FORCE = 0.25
SPEED_MARGIN = 1.5  # particles up to this many times cfg.v_max stay inside the Verlet skin between checks


class InstabilityError(RuntimeError):
    """A run broke a stability criterion; the message names it, the step and the particle."""


@dataclass
class FluidConfig:
    """What a weakly compressible fluid needs (SI units); the switches choose compiled terms."""

    dim: int  # 2 or 3
    kernel: str  # smoothing kernel name (kernels.smoothing.KERNELS)
    h: float  # smoothing length [m]
    dx: float  # initial particle spacing [m]
    rho0: float  # reference density [kg/m^d]
    sound_speed: float  # [m/s]
    nu: float  # kinematic viscosity [m^2/s]
    v_max: float  # expected largest speed [m/s], for the acoustic limit
    g: tuple = (0.0, 0.0, 0.0)  # body force per unit mass [m/s^2]
    eos: str = "linear"
    density: str = "summation"  # n by summation (a density pass) or by the continuity equation (in the force pass)
    walls: bool = False
    phase_solid: tuple = (0,)  # per phase: 1 for a solid (wall) phase
    viscous_renormalise: bool = True  # scale mu so the viscous Laplacian is exact on the initial lattice
    kT: float = 0.0  # thermal energy kB T [J]; 0 compiles the random stress out
    diffusivity: float = 0.0  # solute diffusion coefficient D [m^2/s]; 0 compiles diffusion out
    solute_mass: float = 0.0  # solute molecular mass m0 [kg]; 0 compiles the random flux out
    seed: int = 0  # run seed: the Philox key of every random number
    pairwise_shape: str = ""  # pairwise force (PF-SPH): "cosine" or "gaussian"; "" for none
    strength: tuple = ((0.0,),)  # s_ab [N], one row and column per phase
    h_int: float = 0.0  # pairwise-force cut-off [m], at most the support
    p_background: float = 0.0  # background pressure of the equation of state [Pa]
    phase_rho0: tuple = ()  # reference density per phase [kg/m^d] (solids: ignored); () for rho0 everywhere
    sigma: float = 0.0  # surface tension [N/m (3D), N (2D)], for the capillary time-step limit

    def check(self):
        """Bad multiphase input: a cut-off beyond the neighbour search, a phase pair without s_ab,
        a phase without a positive density."""
        if self.density not in ("summation", "continuity"):
            raise ParameterError(f"density = {self.density!r} is not allowed: must be summation or continuity")
        rho = self.densities()
        if rho.shape != (len(self.phase_solid),) or not np.all(rho > 0):
            raise ParameterError(f"phase densities: one positive density per phase ({len(self.phase_solid)}) is "
                                 f"needed; got {tuple(rho)}")
        if self.pairwise_shape:
            if not 0 < self.h_int <= self.support * (1 + 1e-9):
                raise ParameterError(f"interaction cut-off h_int = {self.h_int:.4g} m is larger than the neighbour-search "
                                     f"radius (the kernel support {self.support:.4g} m) or not positive; "
                                     f"allowed: 0 < h_int <= {self.support:.4g} m")
            s = np.asarray(self.strength, dtype=float)
            phases = len(self.phase_solid)
            if s.shape != (phases, phases) or not np.all(np.isfinite(s)):
                raise ParameterError(f"pairwise strengths: a {phases} x {phases} matrix of s_ab is needed, one per pair "
                                     f"of the {phases} phases; got shape {s.shape}")

    def terms(self) -> fluid.Terms:
        """The compiled-in terms of this configuration."""
        return fluid.Terms(eos=EOS[self.eos], viscous=self.nu > 0, body_force=any(self.g), walls=self.walls,
                           thermal_noise=self.kT > 0 and self.nu > 0, diffusion=self.diffusivity > 0,
                           diffusion_noise=self.diffusivity > 0 and self.solute_mass > 0,
                           pairwise=self.pairwise_shape, phase_viscosity=len(set(self.densities())) > 1,
                           continuity=self.density == "continuity")

    def densities(self) -> np.ndarray:
        """Reference density of each phase [kg/m^d]. All phases share the bulk modulus rho0 c^2 and the
        kinematic viscosity nu, so phase k has mu_k = rho0_k nu and sound speed c (rho0 / rho0_k)^(1/2)."""
        if not self.phase_rho0:
            return np.full(len(self.phase_solid), self.rho0)
        return np.asarray(self.phase_rho0, dtype=float)

    def phase_solid_mask(self, phase: np.ndarray) -> np.ndarray:
        """1 where a particle of ``phase`` is solid."""
        return np.asarray(self.phase_solid, dtype=np.int32)[phase]

    @property
    def support(self) -> float:
        return get_kernel(self.kernel).support(self.h)

    def dt_limits(self) -> dict:
        """The time-step limits [s], by name."""
        fluid_rho = self.densities()[np.asarray(self.phase_solid) == 0]
        rho_min = float(fluid_rho.min())
        sound_speed = self.sound_speed * math.sqrt(self.rho0 / rho_min)  # the lightest phase's
        limits = {"acoustic CFL": CFL_ACOUSTIC * self.h / (sound_speed + self.v_max)}
        if self.sigma > 0:  # capillary waves of wavelength ~h (Brackbill et al. 1992; Morris 2000)
            limits["capillary"] = CFL_ACOUSTIC * math.sqrt(rho_min * self.h**3 / (2 * math.pi * self.sigma))
        if self.nu > 0:
            limits["viscous"] = CFL_VISCOUS * self.h**2 / self.nu
        if self.diffusivity > 0:
            limits["diffusive"] = CFL_VISCOUS * self.h**2 / self.diffusivity
        g = math.sqrt(sum(c * c for c in self.g))
        if g > 0:
            limits["body force"] = CFL_FORCE * math.sqrt(self.h / g)
        return limits

    def model(self) -> fluid.FluidModel:
        k = get_kernel(self.kernel)
        m = fluid.FluidModel()
        m.support = self.support
        m.inv_support = 1.0 / self.support
        m.w_norm = k.norm(self.dim, self.h)
        m.grad_norm = m.w_norm / self.support
        m.rho0 = self.rho0
        m.c2 = self.sound_speed**2
        m.tait_gamma = 7.0
        m.mu = self.rho0 * self.nu
        m.nu = self.nu
        m.eta2 = 1e-4 * self.h**2
        m.g = wp.vec3(*self.g)
        m.wall_dmin = 0.5 * self.dx
        m.kT = self.kT
        m.diffusivity = self.diffusivity
        m.solute_mass = self.solute_mass
        m.key = seed_key(self.seed)
        m.axes = wp.vec3(1.0, 1.0, 1.0 if self.dim == 3 else 0.0)
        m.h_int = self.h_int
        m.inv_h_int = 1.0 / self.h_int if self.h_int > 0 else 0.0
        m.p_background = self.p_background
        return m


@dataclass
class Domain:
    """Box corners [m] and which axes are periodic."""

    lo: tuple
    hi: tuple
    periodic: tuple


_KERNEL_CACHE = {}


def fluid_kernels(cfg: FluidConfig):
    """The compiled (density, acceleration, viscous moment) kernels for this configuration's terms."""
    k = get_kernel(cfg.kernel)
    key = (k.name, cfg.terms())
    if key not in _KERNEL_CACHE:
        _KERNEL_CACHE[key] = fluid.make_fluid_kernels(shape=k.shape, shape_dq=k.shape_dq, terms=key[1])
    return _KERNEL_CACHE[key]


@dataclass
class Solver:
    """Kick-drift-kick integrator over a ``ParticleState``.

    The SPH passes walk a Verlet list of radius r_c (1 + skin). At check points, every
    ``list_schedule(dt)[0]`` steps, it is rebuilt if a particle has moved more than the trigger
    (at least skin r_c / 5) since the last build; below SPEED_MARGIN v_max no particle then
    passes the drift's limit, skin r_c / 2, before the next check. The decision reads only x,
    x_built, dt and the step index, so a restart makes the same ones. At every build the
    particles are sorted into cell order (``reorder``), persistent ids carried along, and with
    ``density = continuity`` n is re-summed. On a CUDA device the step is captured once as a
    CUDA graph and replayed; the time step and the step counter live in device arrays so the
    graph stays valid.
    """

    state: ParticleState
    cfg: FluidConfig
    domain: Domain
    device: str
    reorder: bool = True
    graph: bool = True  # capture the step as a CUDA graph (CUDA devices only)
    skin: float = 0.1  # Verlet skin / support radius
    cluster: int = 1  # particles sharing one Verlet list (neighbours.VerletList; > 1 needs ``reorder``)
    grid: NeighbourGrid = field(init=False)

    def __post_init__(self):
        self.cfg.check()
        self.model = self.cfg.model()
        self.builds = 0  # Verlet-list builds so far
        self.box = make_box(self.domain.lo, self.domain.hi, self.domain.periodic)
        self.grid = NeighbourGrid(lo=self.domain.lo, hi=self.domain.hi, periodic=self.domain.periodic,
                                  radius=self.cfg.support * (1 + self.skin), count=self.state.count,
                                  dim=self.cfg.dim, device=self.device)
        if not (self.cluster == 1 or (self.reorder and 1 < self.cluster <= 64)):
            raise ParameterError(f"parameter 'cluster' = {self.cluster!r} is not allowed: must be 1, or 2 ... 64 "
                                 f"with particles sorted into cells (reorder)")
        self.verlet = VerletList(self.grid, self.box, self.state.count, cluster=self.cluster)
        self.phase_solid = wp.array(np.asarray(self.cfg.phase_solid, dtype=np.int32), dtype=wp.int32,
                                    device=self.device)
        self.terms = self.cfg.terms()
        (self.density_kernel, self.eos_kernel, self.wall_pressure_kernel, self.acceleration_kernel,
         self.moment_kernel, self.virial_kernel) = fluid_kernels(self.cfg)
        self.strength = wp.array(np.asarray(self.cfg.strength, dtype=np.float32), dtype=float, device=self.device)
        self.phase_rho0 = wp.array(self.cfg.densities().astype(np.float32), dtype=float, device=self.device)
        self.phase_mu = wp.array((self.cfg.densities() * self.cfg.nu).astype(np.float32), dtype=float,
                                 device=self.device)  # dynamic viscosity per phase [Pa s]
        self.fault = wp.zeros(4, dtype=wp.int32, device=self.device)
        self.clock_dt = wp.zeros(1, dtype=float, device=self.device)  # dt of the step [s]
        self.clock_step = wp.zeros(1, dtype=wp.int32, device=self.device)  # index of the step
        self._clock = (None, None)  # host copy of (dt, step)
        self._step_cmds = None  # recorded launches, made at the first step (after calibration)
        self._graph = None
        self.graph = self.graph and wp.get_device(self.device).is_cuda

    def _density_inputs(self):
        s, nl = self.state, self.verlet
        return [nl.nbr, nl.count, nl.cluster, s.x, s.mass, s.phase, self.phase_solid, self.phase_rho0, self.box, self.model, s.n,
                s.rho, s.p]

    def _wall_pressure_inputs(self):
        s, nl = self.state, self.verlet
        return [nl.nbr, nl.count, nl.cluster, s.x, s.rho, s.phase, self.phase_solid, self.box, self.model, s.p]

    def _eos_inputs(self):
        s = self.state
        return [s.n, s.mass, s.phase, self.phase_solid, self.phase_rho0, self.model, s.rho, s.p]

    def derive_state(self):
        """rho and P (and, by summation, n) from the current state: on a restart, n comes from the
        checkpoint when the continuity equation carries it."""
        if self.terms.continuity:
            wp.launch(self.eos_kernel, dim=self.state.count, inputs=self._eos_inputs(), device=self.device)
        else:
            self.number_density()
        self.wall_pressure()

    def _acceleration_inputs(self):
        s, nl = self.state, self.verlet
        return [nl.nbr, nl.count, nl.cluster, s.x, s.v, s.mass, s.n, s.rho, s.p, s.phase, self.phase_solid, s.wall_normal,
                s.wall_depth, s.pid, s.conc, self.box, self.model, self.clock_dt, self.clock_step, self.strength,
                self.phase_mu, s.a, s.dcdt, s.dndt]

    def build_neighbours(self, *, sort: bool, from_built: bool = False):
        """Sort into cell order (``sort``) and rebuild the Verlet list at the current positions, or
        at the positions of the last build (``from_built``: a restart rebuilds the same list)."""
        s = self.state
        if sort:
            self.grid.build(s.x)
            self.grid.sort_by_cell([getattr(s, f.name) for f in fields(s)])
        if self.verlet.build(s.x_built if from_built else s.x, s.x_built):
            self._step_cmds = self._graph = None
        self.builds += 1

    def rebuild(self):
        """The list build of a step: sort, rebuild the list and, with the continuity equation, re-sum n."""
        self.build_neighbours(sort=self.reorder)
        if self.terms.continuity:
            self.number_density()

    def list_schedule(self, dt: float) -> tuple:
        """(steps between checks of the list, displacement [m] since the build that rebuilds it)
        for steps of dt [s]. Checks come as often as a particle at SPEED_MARGIN v_max needs to
        cover 3/10 of the skin (skin r_c / 2 - skin r_c / 5), at most every 50 steps; the trigger
        takes what the whole number of steps leaves, skin r_c / 2 - every x reach (at least
        skin r_c / 5), so that such a particle stays within the drift's limit (skin r_c / 2) of
        its position at the build, with builds as rare as that allows."""
        half, least = 0.5 * self.skin * self.cfg.support, 0.2 * self.skin * self.cfg.support
        reach = SPEED_MARGIN * self.cfg.v_max * dt
        every = int(np.clip((half - least) / max(reach, 1e-300), 1, 50))
        return every, max(least, half - every * reach)

    @property
    def launches_per_step(self) -> int:
        """Kernel launches of one step (1 when it is a captured CUDA graph)."""
        if self._step_cmds is None:
            self._record_step()
        return 1 if self._graph is not None else len(self._step_cmds)

    def set_clock(self, dt: float, step: int):
        """dt [s] and index of the next step, in the device clock."""
        if self._clock != (dt, step):
            self.clock_dt.fill_(dt)
            self.clock_step.fill_(step)
            self._clock = (dt, step)

    def number_density(self):
        """n, rho and P of the fluid particles at the current positions and Verlet list."""
        wp.launch(self.density_kernel, dim=self.state.count, inputs=self._density_inputs(), device=self.device)

    def wall_pressure(self):
        """P of the wall particles from the fluid's current pressure field (nothing without walls)."""
        if self.terms.walls:
            wp.launch(self.wall_pressure_kernel, dim=self.state.count, inputs=self._wall_pressure_inputs(),
                      device=self.device)

    def acceleration(self):
        """a (and dC/dt) of the fluid particles from the current n, P, v, C, with the noise of the
        clock's step scaled for its dt."""
        wp.launch(self.acceleration_kernel, dim=self.state.count, inputs=self._acceleration_inputs(),
                  device=self.device)

    def lattice_calibration(self) -> tuple:
        """(n0 [1/m^d], viscous moment) of the current (initial) lattice: the median fluid number
        density and the median second moment of the viscous operator."""
        self.build_neighbours(sort=self.reorder)
        self.number_density()
        fluid_n = self.state.n.numpy()[self.cfg.phase_solid_mask(self.state.phase.numpy()) == 0]
        moment = self.viscous_moment() if self.cfg.viscous_renormalise and self.cfg.nu > 0 else 1.0
        return float(np.median(fluid_n)), moment

    def calibrate(self, n0: float, moment: float):
        """Masses m_i = rho0_k / n0 (phase k of i), so that the lattice of number density n0 is at rest
        at the reference densities whatever the kernel's lattice-sum error; viscosities rho0_k nu / moment,
        so that the viscous Laplacian is exact on that lattice."""
        rho = self.cfg.densities()
        self.state.mass.assign((rho[self.state.phase.numpy()] / n0).astype(np.float32))
        self.model.mu = self.cfg.rho0 * self.cfg.nu / moment
        self.phase_mu.assign((rho * self.cfg.nu / moment).astype(np.float32))
        self._step_cmds = self._graph = None

    def calibrate_mass(self):
        """``calibrate`` with the current lattice's n0 and viscous moment."""
        self.calibrate(*self.lattice_calibration())

    def viscous_moment(self) -> float:
        """Median over fluid particles of the viscous operator's second moment (1 when the
        particles' quadrature is exact; its error is the seed's C2 (Delta/h) term on a lattice)."""
        s = self.state
        moment = wp.zeros(s.count, dtype=float, device=self.device)
        wp.launch(self.moment_kernel, dim=s.count, device=self.device,
                  inputs=[self.verlet.nbr, self.verlet.count, self.verlet.cluster, s.x, s.n, s.phase, self.phase_solid, self.box,
                          self.model, float(self.cfg.dim), moment])
        fluid_mask = self.cfg.phase_solid_mask(s.phase.numpy()) == 0
        return float(np.median(moment.numpy()[fluid_mask]))

    def initialise(self, dt: float):
        """Forces at t = 0 for a first step of dt [s] (once on a fresh state; a restart loads ``a``).
        Their noise is that of step -1 (counter 2^32 - 1)."""
        self.set_clock(dt, -1)
        self.number_density()
        self.wall_pressure()
        self.acceleration()

    def _record_step(self):
        """The launches of one step, arguments packed once (on the CPU packing costs more than a
        small system's kernels); on CUDA also captured as a graph."""
        s = self.state

        def rec(kernel, inputs, dim=s.count):
            return wp.launch(kernel, dim=dim, inputs=inputs, device=self.device, record_cmd=True)

        kick = rec(fluid.kick, [s.v, s.v_carry, s.a, s.phase, self.phase_solid, self.clock_dt, self.clock_step,
                                s.pid, self.fault])
        drift = rec(fluid.drift, [s.x, s.v, self.clock_dt, self.clock_step, self.box, s.x_built,
                                  0.5 * self.skin * self.cfg.support, s.pid, self.fault])
        if self.terms.continuity:  # n from dn/dt of the last force pass; rho and P from n
            density = [rec(fluid.euler_step, [s.n, s.dndt, s.phase, self.phase_solid, self.clock_dt]),
                       rec(self.eos_kernel, self._eos_inputs())]
        else:
            density = [rec(self.density_kernel, self._density_inputs())]
        if self.terms.walls:
            density.append(rec(self.wall_pressure_kernel, self._wall_pressure_inputs()))
        acceleration = rec(self.acceleration_kernel, self._acceleration_inputs())
        steps = [kick, drift, *density, acceleration, kick]
        if self.terms.diffusion:
            steps.append(rec(fluid.euler_step, [s.conc, s.dcdt, s.phase, self.phase_solid, self.clock_dt]))
        steps.append(rec(fluid.advance_clock, [self.clock_step], dim=1))
        self._step_cmds = steps
        if self.graph:
            with wp.ScopedCapture(device=self.device) as capture:
                for cmd in steps:
                    cmd.launch()
            self._graph = capture.graph

    def advance(self, dt: float, first_step: int, count: int):
        """Take ``count`` steps of dt [s], numbered from ``first_step``."""
        s, (every, trigger) = self.state, self.list_schedule(dt)
        self.set_clock(dt, first_step)
        for step in range(first_step, first_step + count):
            if step % every == 0 and self.verlet.moved(s.x, s.x_built, trigger, s.count):
                self.rebuild()
            if self._step_cmds is None:
                self._record_step()
            if self._graph is not None:
                wp.capture_launch(self._graph)
            else:
                for cmd in self._step_cmds:
                    cmd.launch()
        self._clock = (dt, first_step + count)

    def step(self, dt: float, step: int):
        """Advance one step of dt [s]; ``step`` is the index of the step being taken."""
        self.advance(dt, step, 1)

    def particle_stress(self) -> np.ndarray:
        """Per fluid particle, the diagonal of m v v + (1/2) sum_j r_ij F_ij over the SPH pressure and
        pairwise forces (Irving-Kirkwood; zero on solid particles) [J]; divided by a volume, a pressure."""
        s = self.state
        virial = wp.zeros(s.count, dtype=wp.vec3, device=self.device)
        wp.launch(self.virial_kernel, dim=s.count, device=self.device,
                  inputs=[self.verlet.nbr, self.verlet.count, self.verlet.cluster, s.x, s.mass, s.n, s.p, s.phase,
                          self.phase_solid, self.strength,
                          self.box, self.model, virial])
        v = s.v.numpy().astype(np.float64)
        fluid_mask = self.cfg.phase_solid_mask(s.phase.numpy()) == 0
        kinetic = np.where(fluid_mask[:, None], s.mass.numpy()[:, None] * v**2, 0.0)
        return (kinetic + virial.numpy().astype(np.float64))[:, :self.cfg.dim]

    def pressure_tensor(self) -> np.ndarray:
        """Diagonal of the virial pressure tensor of the fluid [Pa]: the sum of ``particle_stress``
        over the box volume V (area in 2D)."""
        length = np.asarray(self.domain.hi) - np.asarray(self.domain.lo)
        volume = float(np.prod(length[:self.cfg.dim]))
        return self.particle_stress().sum(axis=0) / volume

    def check(self):
        """Raise ``InstabilityError`` if a kernel recorded a fault since the last check."""
        flag, step, pid, code = self.fault.numpy()
        if flag:
            raise InstabilityError(f"unstable at step {step}: particle {pid}: {fluid.FAULT_NAMES[code]}")
