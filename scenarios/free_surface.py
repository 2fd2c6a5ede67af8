"""A liquid with a free surface: pairwise-force SPH with no second fluid (Tartakovsky and Meakin
2005; the seed's "free surface and multiphase flow problems").

The liquid's particles attract one another by the pairwise force of strength s_aa and nothing lies
beyond the surface. The pairs' own share of the tension is the liquid's specific interfacial
energy against vacuum, T_aa = -c n^2 s_aa lambda (warpsph.pairwise_parameters). The number density
is summed, so it falls at the surface where the kernel is empty, and the equation of state, whose
background pressure cancels the pairwise force's cohesion in the bulk, pulls the surface's
particles in: the pressure's pair force adds a surface excess of its own. The flat free slab's
Kirkwood-Buff tension is then a fixed multiple of T_aa at a given kernel, h, shape and h_int,
``tension_factor`` (the study free-surface-tension measures it), and s_aa is set so that
tension_factor T_aa = ``sigma``. The continuity equation would leave the surface's density free
but lets the particles heat up at low viscosity (docs/multiphase.md).

``free_slab``: a band of liquid n_y spacings thick across a periodic box, vacuum above and below:
two flat free surfaces, the Kirkwood-Buff sigma = (L_y / 2) <P_N - P_T> over the whole box.
"""

import math

import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import lattice
from warpsph.measure import block_mean
from warpsph.model import Fluid, Model, Phase
from warpsph.pairwise_parameters import PairwiseForces, pairwise_strengths
from warpsph.params import Param, ParameterError, output_times
from warpsph.scenario import Check, Scenario, Setup
from warpsph.scenarios.multiphase import PARAMS as TWO_FLUIDS, frame_stresses, second_half
from warpsph.terms.common import fluid_terms
from warpsph.terms.pairwise import Pairwise
from warpsph.terms.random_stress import RandomStress

LIQUID = 0
TENSION_FACTOR = 1.45  # sigma_KB / T_aa of the flat free slab once settled, 2D, gaussian, quintic h = 1.5 dx,
# h_int = 4.5 dx, kB T = 0, 24 spacings thick (the study free-surface-tension, docs/multiphase.md)


def free_surface_strengths(*, sigma: float, theta0_deg: float, n: float, n_solid: float, h_int: float, dim: int,
                           shape: str = "gaussian", tension_factor: float = 1.0) -> PairwiseForces:
    """s_ab of a liquid (number density n [1/m^d]) with a free surface and a solid (n_solid): the
    liquid's tension against vacuum is tension_factor T_aa (its pairs' own energy T_aa, and the
    pressure's surface excess), so s_aa = sigma / (tension_factor c n^2 |lambda|); Young's law
    against vacuum, sigma_sv - sigma_sl = sigma cos(theta0) with sigma_sv = T_ss = 0 and sigma_sl =
    T_aa - 2 T_sa in the pairs' energies, gives T_sa = T_aa (1 + cos(theta0)) / 2, so
    s_sa = s_aa (n / n_solid) (1 + cos(theta0)) / 2 (phase order: liquid, solid)."""
    two = pairwise_strengths(sigma=2 * sigma / tension_factor, theta0_deg=theta0_deg, n=n, n_solid=n_solid,
                             h_int=h_int, dim=dim, shape=shape, ratio_ab=0.0)  # two fluids alike: sigma_ab = 2 T_aa
    s_aa = two.s[0, 0]
    s_sa = s_aa * (n / n_solid) * (1 + math.cos(math.radians(theta0_deg))) / 2
    return PairwiseForces(s=np.array([[s_aa, s_sa], [s_sa, 0.0]]), bulk_pressure=two.bulk_pressure, sigma=sigma,
                          eps=two.eps)


def liquid(p: dict) -> Model:
    """The pairwise liquid of tension ``sigma``, n summed, the background pressure cancelling the
    cohesion; the random stress where kT > 0."""
    dim, dx = p["dim"], p["dx"]
    n = 1.0 / dx ** dim
    h_int = p["h_int_over_dx"] * dx
    forces = free_surface_strengths(sigma=p["sigma"], theta0_deg=90.0, n=n, n_solid=n, h_int=h_int, dim=dim,
                                    shape=p["shape"], tension_factor=p["tension_factor"])  # no solid here
    capillary = math.sqrt(abs(forces.bulk_pressure) / p["rho0"])  # the flow's speed scale
    thermal = math.sqrt(p["kT"] / (p["rho0"] * dx ** dim))
    if thermal >= capillary:
        raise ParameterError(f"parameter 'kT' = {p['kT']:g} J is not allowed: its thermal speed (kB T / m)^(1/2) = "
                             f"{thermal:.3g} m/s reaches the capillary speed {capillary:.3g} m/s; allowed: kT < "
                             f"{capillary ** 2 * p['rho0'] * dx ** dim:.3g} J")
    # a particle that leaves the surface falls back into the cohesion's well at up to (2 n eps / m)^(1/2) =
    # 2 v_c, with nothing outside to slow it: the neighbour lists' schedule covers 3 v_c
    fluid = Fluid(dim=dim, kernel=p["kernel"], h=p["h_over_dx"] * dx, dx=dx, rho0=p["rho0"],
                  sound_speed=capillary / p["mach"], v_max=max(3 * capillary, 5 * thermal),
                  phases=(Phase("liquid"),), seed=p["seed"])
    terms = fluid_terms({**p, "density": "summation", "delta": 0.0}, nu=p["nu"], p_background=-forces.bulk_pressure)
    terms.append(Pairwise(shape=p["shape"], strength=((forces.s[0, 0],),), h_int=h_int, sigma=p["sigma"]))
    if p["kT"] > 0:
        terms.append(RandomStress(kT=p["kT"]))
    return Model(fluid=fluid, terms=terms)


def free_slab_setup(p: dict) -> Setup:
    dim, dx = p["dim"], p["dx"]
    gap = math.ceil(p["h_int_over_dx"] + 3 * p["h_over_dx"])  # vacuum beyond both kernels' reach
    counts = [p["n_x"], p["n_y"]] + ([p["n_x"]] if dim == 3 else [])
    x = lattice(counts, dx, (0.0, gap * dx, 0.0))
    side_x, side_y = p["n_x"] * dx, (p["n_y"] + 2 * gap) * dx
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(side_x, side_y, side_x if dim == 3 else 0.0),
                    periodic=(True, True, dim == 3))
    return Setup(particles={"x": x, "phase": np.full(len(x), LIQUID)}, model=liquid(p), domain=domain,
                 t_out=p["t_out"], dt=p["dt"])


def free_slab_analyse(p, frames) -> dict:
    """At each stored time of the second half: the Kirkwood-Buff tension over sigma and the normal
    pressure P_N [Pa] (P the sum of the particle stresses over the box, vacuum included; P_N of a
    flat slab is uniform, so the box's P_yy is it); their means with the standard errors of block
    means; the number density over n0 of the bulk (the median particle's) and of the outermost rows
    at the last frame."""
    setup = free_slab_setup(p)
    g = frames["particles/all"]
    times = g["position/time"][:]
    later = second_half(times)
    dim = p["dim"]
    side_x, side_y = setup.domain.hi[0], setup.domain.hi[1]
    area = side_x ** (dim - 1)
    ratios, normal = [], []
    for kinetic, virial, _ in frame_stresses(setup, frames, later):
        pressure = (kinetic + virial).sum(axis=0) / (area * side_y)
        ratios.append(0.5 * side_y * (pressure[1] - np.delete(pressure, 1).mean()) / p["sigma"])
        normal.append(pressure[1])
    blocks = min(10, len(later))
    sigma, sigma_error = block_mean(np.array(ratios), blocks)
    p_n, p_n_error = block_mean(np.array(normal), blocks)
    n = g["number_density/value"][later[-1]].astype(np.float64) * p["dx"] ** dim
    y = g["position/value"][later[-1]][:, 1]
    outermost = (y < y.min() + 0.5 * p["dx"]) | (y > y.max() - 0.5 * p["dx"])
    return {"time": times[later], "sigma_over_prescribed": np.array(ratios), "mean_sigma_over_prescribed": float(sigma),
            "sigma_error": float(sigma_error),
            "normal_pressure": float(p_n), "normal_pressure_error": float(p_n_error),
            "cohesion": float(abs(setup.model.term("pressure").p_background)),
            "bulk_n_over_n0": float(np.median(n)), "surface_n_over_n0": float(np.median(n[outermost]))}


BULK_BOUND = 0.005  # |n_bulk / n0 - 1|: half the 1% by which the cohesion |p_int| = rho0 c^2 / 100 (Mach 0.1)
# compresses the bulk where no background pressure balances it (the default without one: 1.1% dense)


def free_slab_check(p, results):
    """Mechanical equilibrium with vacuum: the normal pressure zero within 3 standard errors, and the
    bulk at n0, its pressure balancing the cohesion (the tension settles over about 100 ms, 12,000
    steps; the study free-surface-tension holds it against the tension factor)."""
    t = f"t = {results['time'][0]:g} ... {results['time'][-1]:g} s"
    return [Check(f"|P_N| / its standard error, P_N the slab's normal pressure over {t} (|p_int| = "
                  f"{results['cohesion']:.3g} Pa)", abs(results["normal_pressure"]) / results["normal_pressure_error"],
                  3.0, "mechanical equilibrium: the normal stress of vacuum, zero"),
            Check(f"|n / n0 - 1| of the bulk at t = {results['time'][-1]:g} s", abs(results["bulk_n_over_n0"] - 1),
                  BULK_BOUND, "the bulk's pressure balances the cohesion at n0 (the background pressure -p_int)")]


# the number density is summed: density diffusion (which needs the continuity equation) is not among them
PARAMS = {**{k: v for k, v in TWO_FLUIDS.items()
             if k not in ("density", "delta", "density_ratio", "viscosity_ratio", "theta0")},
          "n_y": Param(24, "", "particles across the slab", low=4, high=4096),
          "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
          "rho0": Param(1e3, "kg/m^3", "density of the liquid", low=0.0, low_open=True),
          "sigma": Param(1e-5, "N/m (3D), N (2D)", "surface tension of the liquid against vacuum", low=0.0,
                         low_open=True),
          "tension_factor": Param(TENSION_FACTOR, "", "the flat free surface's sigma_KB / T_aa at this kernel, h, "
                                  "shape and h_int (the default: free-surface-tension's, 2D, gaussian, h = 1.5 dx, "
                                  "h_int = 4.5 dx)", low=0.0, low_open=True),
          "kT": Param(0.0, "J", "thermal energy of the random stress (0: none)", low=0.0),
          # 4860 steps, the normal pressure over the second half (the tension settles only after about 100 ms)
          "t_out": output_times(tuple(round(0.024 + k * 2e-3, 6) for k in range(9)))}
FREE_SLAB = Scenario("free_slab", "a periodic band of pairwise liquid in vacuum: two flat free surfaces", PARAMS,
                     free_slab_setup, free_slab_analyse, free_slab_check)
