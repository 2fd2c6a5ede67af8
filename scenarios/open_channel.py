"""An open channel: plane Poiseuille flow fed through an inlet and drained through an outlet
(warpsph.terms.open_boundaries).

x runs along the channel from the inlet plane x = 0 to the outlet plane x = L_f (``length``
widths), y across it between the no-slip walls y < 0 and y > W. The inlet buffer (x < 0) moves
with the inflow of mean ``u_mean`` (Re = u_mean W / nu), parabolic or uniform; the outlet buffer
(x > L_f) is held at ``p_out``; with ``drive`` = pressure the inlet is held instead at p_in = p_out
+ 12 mu u_mean L_f / W^2 and the fluid starts from rest (its check: the flow rate against the
pressure drop's). Beyond the outlet the free particles wait on their parking sites. The fluid
starts with the inflow's profile at rest pressure. Its results, over the frames after
``settle`` of the run: the relative L2 error of each row's time-mean v_x against the Poiseuille
profile 6 U y (W - y) / W^2 in the developed part (``developed`` widths from each plane), the flow
rate there against U W, the rate at which the inlet gives the fluid particles against U W / dx^2,
and the fluid's mean density against rho0; at ``kT`` > 0 (the random stress) also the kinetic
temperature about each row's mean a support deep at each plane and in the developed part. 2D.
"""

import math

import numpy as np

from warpsph.analytic import relative_l2
from warpsph.domain import Domain
from warpsph.geometry import Body, HalfSpace
from warpsph.kernels.smoothing import get_kernel
from warpsph.model import Fluid, Model, Phase
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario, Setup, solid_and_fluid
from warpsph.scenarios.channel import CHANNEL, FLUID, WALL
from warpsph.solver import SKIN
from warpsph.terms.common import fluid_terms
from warpsph.measure import block_mean, layer_temperatures
from warpsph.terms.open_boundaries import FREE, INLET, OUTLET, OpenBoundaries
from warpsph.terms.random_stress import RandomStress
from warpsph.terms.walls import Walls

PARAMS = {**{k: v for k, v in CHANNEL.items() if k not in ("t_out", "slip_length", "viscosity_ratio")},
          # 16: the inlet's lanes carry U W (1 + 1 / (2 n^2)), the midpoint rule of the parabola, 0.2% over
          "n_across": Param(16, "", "fluid particles across the channel", low=4, high=4096),
          "length": Param(4.0, "", "the channel's length between the planes, in widths", low=1.0, high=1000.0),
          "reynolds": Param(5.0, "", "Re = u_mean W / nu", low=0.0, low_open=True, high=100.0),
          "drive": Param("inflow", "", "what drives the flow: the inflow's profile, or the two pressures p_in = "
                         "p_out + 12 mu u_mean L_f / W^2 (from rest)", choices=("inflow", "pressure")),
          "inflow": Param("parabolic", "", "the inflow's profile", choices=("parabolic", "uniform")),
          "p_out": Param(0.0, "Pa", "the outlet's pressure (the equation of state's: 0 at rho0)"),
          "mach": Param(0.02, "", "Mach number of the inflow's peak (the pressure drop over rho0 c^2 is 48 Ma^2 ... "
                                  "small: the fluid's density within 0.5% of rho0)", low=0.0, low_open=True, high=0.5),
          "kT": Param(0.0, "J", "thermal energy kB T of the random stress (0: none)", low=0.0),
          "reserve": Param(0.1, "", "free particles at the start, as a fraction of the fluid's", low=0.0, low_open=True,
                           high=2.0),
          "t_end": Param(1.0, "s", "simulated time", low=0.0, low_open=True),
          "frames": Param(50, "", "frames stored, evenly spaced in time", low=4, high=100000),
          "settle": Param(0.5, "", "fraction of the run left out of the statistics", low=0.0, high=0.95),
          "developed": Param(1.0, "", "widths from each plane left out of the developed part", low=0.0, high=100.0)}


def open_channel_setup(p):
    if p["dim"] != 2:
        raise ParameterError(f"parameter 'dim' = {p['dim']}: the open channel is 2D; allowed: 2")
    W = p["width"]
    dx = W / p["n_across"]
    h = p["h_over_dx"] * dx
    support = get_kernel(p["kernel"]).support(h)
    layers = math.ceil(support / dx)
    length = round(p["length"] * p["n_across"]) * dx
    depth = (layers + 1) * dx  # each buffer: a support and a spacing
    u_mean = p["reynolds"] * p["nu"] / W
    pressure = p["drive"] == "pressure"
    peak = 1.5 * u_mean if p["inflow"] == "parabolic" or pressure else u_mean
    radius = (1 + SKIN) * support  # a list's radius: the parking sites are farther apart than that
    spacing = 1.2 * radius
    rows = int((W - 2 * 1.1 * radius) // spacing) + 1
    if rows < 1:
        raise ParameterError(f"parameter 'n_across' = {p['n_across']}: the channel is too narrow for the parking "
                             f"sites, {2.2 * radius / dx:.1f} spacings; allowed: n_across >= {math.ceil(2.3 * radius / dx)}")
    fluid_count = p["n_across"] * round(p["length"] * p["n_across"])
    reserve = max(2 * p["n_across"], math.ceil(p["reserve"] * fluid_count))
    sites = 2 * reserve
    x_site = length + depth + 1.1 * radius
    x_end = x_site + spacing * math.ceil(sites / rows)
    back = -depth - 2 * dx
    domain = Domain(lo=(back, -layers * dx, 0.0), hi=(back + math.ceil((x_end - back) / dx) * dx, W + layers * dx, 0.0),
                    periodic=(False, False, False))
    v_thermal = math.sqrt(p["kT"] / (p["rho0"] * dx ** 2))  # 6 of them: a draw beyond is exp(-18)
    fluid = Fluid(dim=2, kernel=p["kernel"], h=h, dx=dx, rho0=p["rho0"], sound_speed=peak / p["mach"],
                  v_max=max(peak, 6 * v_thermal),
                  phases=(Phase("fluid"), Phase("wall", solid=True)), seed=p.get("seed", 0))
    bodies = (Body("bottom", HalfSpace((0.0, 0.0, 0.0), (0.0, 1.0, 0.0))),
              Body("top", HalfSpace((0.0, W, 0.0), (0.0, -1.0, 0.0))))
    # the walls and the fluid from the inlet buffer's back to the outlet buffer's end, filled as if periodic
    span = Domain(lo=(-depth, -layers * dx, 0.0), hi=(length + depth, W + layers * dx, 0.0),
                  periodic=(True, False, False))
    particles, filling = solid_and_fluid(bodies, span, fluid, solid_phase=WALL)
    x, fluid_at = particles["x"], particles["phase"] == FLUID
    role = np.where(fluid_at & (x[:, 0] < 0), INLET, np.where(fluid_at & (x[:, 0] >= length), OUTLET, 0))
    # the free particles on their sites, site k for queue number k (the term's queue)
    k = np.arange(reserve)
    parked = np.column_stack([x_site + spacing * (k // rows), 1.1 * radius + spacing * (k % rows), np.zeros(reserve)])
    extra = {"x": parked, "v": np.zeros_like(parked), "phase": np.full(reserve, FLUID), "body": np.full(reserve, -1),
             "wall_normal": np.zeros_like(parked), "wall_depth": np.zeros(reserve)}
    particles = {name: np.concatenate([particles[name], extra[name]]) for name in particles}
    role = np.concatenate([role, np.full(reserve, FREE)])
    # the inlet buffer last: its ids the highest, so that id + N (N particles) is new at every place filled
    order = np.argsort(role == INLET, kind="stable")
    particles = {name: v[order] for name, v in particles.items()}
    role = role[order]
    n = len(role)
    particles["pid"] = np.arange(n, dtype=np.int32)
    particles["open_role"] = role
    particles["open_queue"] = np.where(role == FREE, np.cumsum(role == FREE) - 1, 0)  # the sites' order
    inflow = (lambda y: 6 * u_mean * np.clip(y / W, 0, 1) * (1 - np.clip(y / W, 0, 1))) if p["inflow"] == "parabolic" \
        else (lambda y: np.full_like(y, u_mean))
    moving = (particles["phase"] == FLUID) & (role != FREE) & (not pressure)  # driven by pressure: from rest
    particles["v"][moving, 0] = inflow(particles["x"][moving, 1])
    open_terms = OpenBoundaries(x_in=0.0, depth_in=depth, width=W, u_mean=u_mean, parabolic=p["inflow"] == "parabolic",
                                x_out=length, depth_out=depth, p_out=p["p_out"], lanes=p["n_across"],
                                p_in=p["p_out"] + 12 * p["rho0"] * p["nu"] * u_mean * length / W ** 2 if pressure else None,
                                site_origin=(x_site, 1.1 * radius, 0.0), site_spacing=spacing, site_rows=rows,
                                sites=sites, id_stride=n)
    terms = fluid_terms(p, nu=p["nu"]) + [Walls(bodies=bodies), open_terms]
    terms += [RandomStress(kT=p["kT"])] if p["kT"] > 0 else []
    s = Setup(particles=particles, model=Model(fluid=fluid, terms=terms), domain=domain,
              t_out=tuple(np.linspace(0.0, p["t_end"], p["frames"] + 1)[1:]), dt=p["dt"],
              porosity=(filling.porosity, filling.geometric_porosity))
    s.frame_fields = ("position", "velocity", "density", "id", "species", "open_role")
    return s


def open_channel_analyse(p, frames) -> dict:
    """Over the frames after ``settle``: the developed part's time-mean v_x (each row of particles)
    against the Poiseuille profile (relative L2), its flow rate against U W and the rate's rms over
    the frames, the inlet's particle rate against U W / dx^2, and the fluid's mean density."""
    g = frames["particles/all"]
    times = g["position/time"][:]
    used = np.flatnonzero(np.arange(len(times)) >= p["settle"] * len(times))
    W, n = p["width"], p["n_across"]
    dx = W / n
    length = round(p["length"] * n) * dx
    u_mean = p["reynolds"] * p["nu"] / W
    lo, hi = p["developed"] * W, length - p["developed"] * W
    sums, counts, rates, densities, counted = np.zeros(n), np.zeros(n), [], [], []
    created, seen = np.zeros(n), set()  # per inlet lane: the places filled so far (new ids, each counted once)
    for k in range(len(times)):
        x, v, role, pid = (g[f"{name}/value"][k] for name in ("position", "velocity", "open_role", "id"))
        lane = np.clip(np.floor(x[:, 1] / dx).astype(int), 0, n - 1)
        new = (pid >= len(pid)) & ~np.isin(pid, list(seen))  # ids past the count: places filled at the inlet
        np.add.at(created, lane[new], 1)
        seen.update(pid[new].tolist())
        if k not in used:
            continue
        inside = (role == 0) & (g["species/value"][k] == FLUID)
        developed = inside & (x[:, 0] > lo) & (x[:, 0] < hi)
        np.add.at(sums, lane[developed], v[developed, 0])
        np.add.at(counts, lane[developed], 1)
        rates.append(np.mean(v[developed, 0]) / u_mean)
        densities.append(np.mean(g["density/value"][k][inside]) / p["rho0"])
        # each lane's continuous count: the places filled plus the lattice's phase, its front's distance past
        # the plane behind x_in (the count steps by one as the phase wraps)
        front = np.full(n, -np.inf)
        inlet = role == INLET
        np.maximum.at(front, lane[inlet], x[inlet, 0])
        counted.append(created.sum() + np.sum(front / dx + 1))
    y = (np.arange(n) + 0.5) * dx
    exact = 6 * u_mean * y * (W - y) / W ** 2
    span = times[used[-1]] - times[used[0]]
    return {**(temperatures(p, g, used) if p["kT"] > 0 else {}), "profile": sums / counts, "exact": exact, "l2_error": float(relative_l2(sums / counts, exact)),
            "flow_rate_ratio": float(np.mean(rates)), "flow_rate_rms": float(np.std(rates)),
            "inlet_rate_ratio": float((counted[-1] - counted[0]) / span / (u_mean * W / dx ** 2)),
            "density_ratio": float(np.mean(densities)), "frames_used": len(used)}


def temperatures(p, g, used) -> dict:
    """m <(v - <v>)_a^2> / kB T of the fluid a support deep at the inlet, in the developed part and a
    support deep at the outlet, <v> the mean over the frames ``used`` of each row of particles in each,
    with the block error over the frames."""
    W, n = p["width"], p["n_across"]
    dx = W / n
    length = round(p["length"] * n) * dx
    reach = get_kernel(p["kernel"]).support(p["h_over_dx"] * dx)
    edges = [0.0, reach, p["developed"] * W, length - p["developed"] * W, length - reach, length]
    frames = []
    for k in used:
        x, v, role = g["position/value"][k], g["velocity/value"][k], g["open_role/value"][k]
        inside = (role == 0) & (g["species/value"][k] == FLUID)
        layer = np.where(inside, np.searchsorted(edges, x[:, 0]) - 1, -1)
        frames.append((layer, np.clip(np.floor(x[:, 1] / dx).astype(int), 0, n - 1), np.array(v, dtype=np.float64)))
    sums, counts = np.zeros((5, n, 2)), np.zeros((5, n, 1))
    for layer, row, v in frames:
        ok = (layer >= 0) & (layer < 5)
        np.add.at(sums, (layer[ok], row[ok]), v[ok])
        np.add.at(counts, (layer[ok], row[ok]), 1)
    mean = sums / np.maximum(counts, 1)
    series = []
    for layer, row, v in frames:
        ok = (layer >= 0) & (layer < 5)
        excess = np.where(ok[:, None], v - mean[np.clip(layer, 0, 4), row], 0.0)
        series.append(layer_temperatures(np.where(ok, layer, np.nan)[None], excess[None], g["mass"][:], p["kT"], 2,
                                         np.arange(6) - 0.5)[0].mean(axis=1))  # the layers' indices binned
    value, error = block_mean(np.array(series))
    return {"temperature_ratio": value[[0, 2, 4]], "temperature_error": error[[0, 2, 4]]}


def open_channel_check(p, r):
    if p["drive"] == "pressure":
        return [Check("|Q / Q(dp) - 1| in the developed part", abs(r["flow_rate_ratio"] - 1), 0.02,
                      "Q(dp) = W^3 (p_in - p_out) / (12 mu L_f)"),
                Check("|<rho> / rho0 - 1| of the fluid", abs(r["density_ratio"] - 1), 0.005, "rho0")]
    return [Check("relative L2 error of the time-mean v_x in the developed part", r["l2_error"], 0.01,
                  "plane Poiseuille flow"),
            Check("|Q / (U W) - 1| in the developed part", abs(r["flow_rate_ratio"] - 1), 0.01, "the inflow's flux"),
            Check("|inlet particle rate / (U W / dx^2) - 1|", abs(r["inlet_rate_ratio"] - 1), 0.005, "the inflow's flux"),
            Check("|<rho> / rho0 - 1| of the fluid", abs(r["density_ratio"] - 1), 0.005, "rho0")] + [
            Check(f"|m <(v - <v>)^2> / kB T - 1| {where} (its standard error {e:.2g})", abs(t - 1), 0.03,
                  "equipartition at kB T") for where, t, e in zip(("at the inlet", "in the developed part", "at the outlet"),
                                                                 r.get("temperature_ratio", ()),
                                                                 r.get("temperature_error", ()))]


OPEN_CHANNEL = Scenario("open_channel", "plane Poiseuille flow through an inlet and an outlet", PARAMS,
                        open_channel_setup, open_channel_analyse, open_channel_check)
