"""A liquid with a free surface: pairwise-force SPH with no second fluid (Tartakovsky and Meakin
2005; the seed's "free surface and multiphase flow problems").

The liquid's particles attract one another by the pairwise force of strength s_aa and nothing lies
beyond the surface. Its tension is the liquid's own specific interfacial energy against vacuum,
T_aa = -c n^2 s_aa lambda (warpsph.pairwise_parameters), set by ``sigma``. The number density
follows the continuity equation from n0, summed afresh at list builds only where the kernel is
full (a summation would halve it at the surface: warpsph.terms.free_continuity); the equation of
state's background pressure is the pairwise force's cohesion, so the bulk starts at rest at rho0
and the surface is free of stress. The viscosity is renormalised on the bulk (the median
particle's moment).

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
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario, Setup
from warpsph.scenarios.multiphase import PARAMS as TWO_FLUIDS, frame_stresses, second_half
from warpsph.terms.common import fluid_terms
from warpsph.terms.free_continuity import FreeContinuity
from warpsph.terms.pairwise import Pairwise
from warpsph.terms.random_stress import RandomStress

LIQUID = 0


def free_surface_strengths(*, sigma: float, theta0_deg: float, n: float, n_solid: float, h_int: float, dim: int,
                           shape: str = "gaussian") -> PairwiseForces:
    """s_ab of a liquid (number density n [1/m^d]) with a free surface and a solid (n_solid): the
    liquid's tension against vacuum is its own energy, sigma = T_aa, so s_aa = sigma / (c n^2
    |lambda|); Young's law against vacuum, sigma_sv - sigma_sl = sigma cos(theta0) with sigma_sv =
    T_ss = 0 and sigma_sl = T_aa - 2 T_sa, gives T_sa = T_aa (1 + cos(theta0)) / 2, so
    s_sa = s_aa (n / n_solid) (1 + cos(theta0)) / 2 (phase order: liquid, solid)."""
    two = pairwise_strengths(sigma=2 * sigma, theta0_deg=theta0_deg, n=n, n_solid=n_solid, h_int=h_int, dim=dim,
                             shape=shape, ratio_ab=0.0)  # two fluids alike: sigma_ab = 2 T_aa
    s_aa = two.s[0, 0]
    s_sa = s_aa * (n / n_solid) * (1 + math.cos(math.radians(theta0_deg))) / 2
    return PairwiseForces(s=np.array([[s_aa, s_sa], [s_sa, 0.0]]), bulk_pressure=two.bulk_pressure, sigma=sigma,
                          eps=two.eps)


def liquid(p: dict) -> Model:
    """The pairwise liquid of ``sigma``, n by free_continuity, the background pressure cancelling the
    cohesion; the random stress where kT > 0."""
    dim, dx = p["dim"], p["dx"]
    n = 1.0 / dx ** dim
    h_int = p["h_int_over_dx"] * dx
    forces = free_surface_strengths(sigma=p["sigma"], theta0_deg=90.0, n=n, n_solid=n, h_int=h_int, dim=dim,
                                    shape=p["shape"])  # the liquid's own strength: no solid here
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
    terms = [FreeContinuity() if t.name == "continuity" else t
             for t in fluid_terms({**p, "density": "continuity", "delta": 0.0}, nu=p["nu"],
                                  p_background=-forces.bulk_pressure)]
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
    means; the same tension on the initial lattice (before the surface relaxes); the number density
    over n0 of the bulk (the median particle's) and of the outermost rows at the last frame."""
    setup = free_slab_setup(p)
    g = frames["particles/all"]
    times = g["position/time"][:]
    later = second_half(times)
    dim = p["dim"]
    side_x, side_y = setup.domain.hi[0], setup.domain.hi[1]
    area = side_x ** (dim - 1)
    ratios, normal = [], []
    for kinetic, virial, _ in frame_stresses(setup, frames, [0, *later]):
        pressure = (kinetic + virial).sum(axis=0) / (area * side_y)
        ratios.append(0.5 * side_y * (pressure[1] - np.delete(pressure, 1).mean()) / p["sigma"])
        normal.append(pressure[1])
    blocks = min(10, len(later))
    sigma, sigma_error = block_mean(np.array(ratios[1:]), blocks)
    p_n, p_n_error = block_mean(np.array(normal[1:]), blocks)
    n = g["number_density/value"][later[-1]].astype(np.float64) * p["dx"] ** dim
    y = g["position/value"][later[-1]][:, 1]
    outermost = (y < y.min() + 0.5 * p["dx"]) | (y > y.max() - 0.5 * p["dx"])
    return {"time": times[later], "sigma_over_prescribed": np.array(ratios[1:]), "mean_sigma_over_prescribed": float(sigma),
            "sigma_error": float(sigma_error), "lattice_sigma_over_prescribed": float(ratios[0]),
            "normal_pressure": float(p_n), "normal_pressure_error": float(p_n_error),
            "cohesion": float(abs(setup.model.term("pressure").p_background)),
            "bulk_n_over_n0": float(np.median(n)), "surface_n_over_n0": float(np.median(n[outermost]))}


BULK_BOUND = 0.005  # |n_bulk / n0 - 1|: half the 1% by which the cohesion |p_int| = rho c^2 / 100 (Mach 0.1)
# would compress the bulk were the surface's pressure not free


def free_slab_check(p, results):
    """Mechanical equilibrium with vacuum: the normal pressure zero within 3 standard errors, and the
    bulk at n0 (its equation-of-state pressure balancing the cohesion)."""
    t = f"t = {results['time'][0]:g} ... {results['time'][-1]:g} s"
    return [Check(f"|P_N| / its standard error, P_N the slab's normal pressure over {t} (|p_int| = "
                  f"{results['cohesion']:.3g} Pa)", abs(results["normal_pressure"]) / results["normal_pressure_error"],
                  3.0, "mechanical equilibrium: the normal stress of vacuum, zero"),
            Check(f"|n / n0 - 1| of the bulk at t = {results['time'][-1]:g} s", abs(results["bulk_n_over_n0"] - 1),
                  BULK_BOUND, "the bulk's pressure balances the cohesion at n0 (the background pressure -p_int)")]


# the number density is free_continuity's, and density diffusion does not keep a pairwise liquid's pressures
PARAMS = {**{k: v for k, v in TWO_FLUIDS.items()
             if k not in ("density", "delta", "density_ratio", "viscosity_ratio", "theta0")},
          "n_y": Param(24, "", "particles across the slab", low=4, high=4096),
          "nu": Param(1e-6, "m^2/s", "kinematic viscosity", low=0.0, low_open=True),
          "rho0": Param(1e3, "kg/m^3", "density of the liquid", low=0.0, low_open=True),
          "sigma": Param(1e-5, "N/m (3D), N (2D)", "surface tension of the liquid against vacuum (T_aa)", low=0.0,
                         low_open=True),
          "kT": Param(0.0, "J", "thermal energy of the random stress (0: none)", low=0.0)}
FREE_SLAB = Scenario("free_slab", "a periodic band of pairwise liquid in vacuum: two flat free surfaces", PARAMS,
                     free_slab_setup, free_slab_analyse, free_slab_check)
