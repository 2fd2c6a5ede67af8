"""Benchmarks: time per step of a periodic fluid box against Warp's own SPH example.

    warpsph bench [--device cuda] [--dim 3] [--sizes 1e5,1e6] [--variants ...] [--poiseuille]

Every row is measured in the same process on the same device. The baseline is the algorithm of
``warp/examples/core/example_sph.py`` (its kernels: grid rebuild, density pass, force pass,
bounds, kick, drift; threads in grid order, no particle reordering, no CUDA graph) on a lattice
of spacing h/3 (about 113 neighbours inside its support h) with the same N. Speeds are
reported as ns per particle-step and as ratios to the baseline, with the Verlet-list builds per
100 timed steps, the time of one build (sort, list, and n re-summed with the continuity
equation) and the time per step between builds (variants compared at the same number of
builds); absolute times mean something only on a GPU (on the CPU Warp runs each kernel on one
thread).
"""

import tempfile
import time

import numpy as np
import warp as wp

from warpsph.kernels.philox import philox4x32_10, seed_key, unit_uniform4, vec2u, vec4u
from warpsph.params import ParameterError, resolve
from warpsph.members import batch
from warpsph.run import run
from warpsph.scenario import Setup
from warpsph.scenarios import get_scenario
from warpsph.solver import Solver
from warpsph.state import State
from warpsph.terms.random_stress import RandomStress

GRAPH = {"reorder": True, "graph": True}
# the two-phase variants' slab: the cosine shape, pairwise forces within 3 dx, h = dx
SLAB_3DX = {"shape": "cosine", "h_over_dx": 1.0, "h_int_over_dx": 3.0}
# the Taylor-Green variants' vortex: on the unperturbed lattice, quintic kernel at h = dx, with the continuity equation
TG_LATTICE = {"kernel": "quintic", "h_over_dx": 1.0, "perturb": 0.0, "density": "continuity"}
# name -> (Solver options, scenario, scenario overrides, terms added to the scenario's); all with a support of 3 dx
VARIANTS = {
    "plain": ({"reorder": False, "graph": False}, "box", {}, ()),
    "reorder": ({"reorder": True, "graph": False}, "box", {}, ()),
    "reorder+graph": (GRAPH, "box", {}, ()),
    "skin0.2+graph": ({**GRAPH, "skin": 0.2}, "box", {}, ()),
    "wendland+graph": (GRAPH, "box", {"kernel": "wendland_c2", "h_over_dx": 1.5}, ()),
    "continuity+graph": (GRAPH, "box", {"density": "continuity"}, ()),  # one neighbour pass per step
    "wendland+continuity+graph": (GRAPH, "box", {"kernel": "wendland_c2", "h_over_dx": 1.5, "density": "continuity"},
                                  ()),
    # one Verlet list per cluster of 8 or 16 cell-sorted particles: memory against speed
    "cluster8+continuity+graph": ({**GRAPH, "cluster": 8}, "box", {"density": "continuity"}, ()),
    "cluster16+continuity+graph": ({**GRAPH, "cluster": 16}, "box", {"density": "continuity"}, ()),
    # list-free: the passes visit the particles of the cells around each particle (no list in memory)
    "cells+continuity+graph": ({**GRAPH, "search": "cells"}, "box", {"density": "continuity"}, ()),
    "cells+noise+two-phase+graph": ({**GRAPH, "search": "cells"}, "slab", SLAB_3DX, (RandomStress(kT=4.11e-21),)),
    # the regularisation terms (warpsph.terms.shifting, transport_velocity, density_diffusion) on the fast path,
    # against the same flow without them: the Taylor-Green vortex at Re = 100
    "tg+continuity+graph": (GRAPH, "taylor_green", {**TG_LATTICE, "method": "wcsph"}, ()),
    "tg+shifting+continuity+graph": (GRAPH, "taylor_green", {**TG_LATTICE, "method": "shifting", "shifting": 2.0}, ()),
    "tg+transport+continuity+graph": (GRAPH, "taylor_green", {**TG_LATTICE, "method": "transport", "transport": 1.0},
                                      ()),
    "tg+delta+continuity+graph": (GRAPH, "taylor_green", {**TG_LATTICE, "method": "wcsph", "delta": 0.1}, ()),
    # the vortex rebuilds its lists every fourth step: a wider skin, longer lists and fewer builds
    "tg+shifting+continuity+skin0.2+graph": ({**GRAPH, "skin": 0.2}, "taylor_green",
                                             {**TG_LATTICE, "method": "shifting", "shifting": 2.0}, ()),
    "noise+graph": (GRAPH, "thermal_box", {"kT": 4.11e-21}, ()),  # random stress only
    # two fluids (PF-SPH slab, pairwise force within 3 dx) with the random stress
    "noise+two-phase+graph": (GRAPH, "slab", SLAB_3DX, (RandomStress(kT=4.11e-21),)),
    # the same with a viscosity per phase (nu_b = 10 nu_a: the a-b pairs' harmonic mean compiled in)
    "noise+two-phase+viscosities+graph": (GRAPH, "slab", {**SLAB_3DX, "viscosity_ratio": 10.0},
                                          (RandomStress(kT=4.11e-21),)),
}


def mean_neighbours(setup: Setup) -> float:
    """Neighbours within the support on the initial lattice (self excluded)."""
    f = setup.model.fluid
    rc, dx, dim = f.support, f.dx, f.dim
    k = int(np.ceil(rc / dx))
    offsets = np.array(np.meshgrid(*[np.arange(-k, k + 1)] * dim, indexing="ij")).reshape(dim, -1).T
    r = np.linalg.norm(offsets * dx, axis=1)
    return float(np.count_nonzero((r < rc * (1 - 1e-9)) & (r > 0)))


def _time(advance, steps: int, device, builds=lambda: 0) -> tuple:
    """(seconds per step, list builds per 100 steps) of ``advance(steps)`` after ``advance(3)`` to
    warm up (``advance(count)`` takes count steps, as a run does between two outputs);
    ``builds()`` counts the builds so far."""
    advance(3)  # warm-up: compilation, graph capture
    wp.synchronize_device(device)
    built = builds()
    t0 = time.perf_counter()
    advance(steps)
    wp.synchronize_device(device)
    return (time.perf_counter() - t0) / steps, 100 * (builds() - built) / steps


def one_at_a_time(step):
    """``advance(count)`` for ``_time`` from a function that takes one step."""
    def advance(count):
        for _ in range(count):
            step()
    return advance


def _memory(device) -> int:
    return wp.get_mempool_used_mem_current(device) if device.is_cuda and wp.is_mempool_enabled(device) else 0


def _peak(device) -> int:
    """The process's high-water mark of the memory pool [B] (no reset: a variant's peak where it is
    the process's largest, e.g. alone in it)."""
    return wp.get_mempool_used_mem_high(device) if device.is_cuda and wp.is_mempool_enabled(device) else 0


def held_bytes(*holders) -> int:
    """Bytes of the distinct Warp arrays that ``holders`` (objects, or dicts of arrays) keep as
    attributes or values, one level deep: what a solver's state, grid and neighbours hold on any
    device (not the temporaries of a sort)."""
    arrays = {}
    for h in holders:
        for v in (h.values() if isinstance(h, dict) else vars(h).values()):
            for a in (v.values() if isinstance(v, dict) else (v,)):
                if isinstance(a, wp.array) and a.ptr:
                    arrays[a.ptr] = a.capacity
    return sum(arrays.values())


@wp.kernel
def box_on_device(counts: wp.vec3i, dx: wp.float64, v_rms: float, key: vec2u, x: wp.array(dtype=wp.vec3),
                  v: wp.array(dtype=wp.vec3), pid: wp.array(dtype=wp.int32)):
    """Particle i of the box's lattice (warpsph.geometry.lattice: (k + 1/2) dx, the last axis
    fastest; an axis of one cell stays at 0), its id, and a velocity uniform with rms v_rms per
    axis drawn by Philox from (i, key)."""
    i = wp.tid()
    k = wp.vec3i(i // (counts[1] * counts[2]), (i // counts[2]) % counts[1], i % counts[2])
    p = wp.vec3(0.0)
    for a in range(3):
        if counts[a] > 1:
            p[a] = float((wp.float64(k[a]) + wp.float64(0.5)) * dx)
    x[i] = p
    u = unit_uniform4(philox4x32_10(vec4u(wp.uint32(i), wp.uint32(0), wp.uint32(0), wp.uint32(0)), key))
    v[i] = v_rms * wp.vec3(u[0], wp.where(counts[1] > 1, u[1], 0.0), wp.where(counts[2] > 1, u[2], 0.0))
    pid[i] = i


def time_warpsph(n_target: int, *, dim: int, device, steps: int, options: dict, scenario: str, overrides: dict,
                 terms: tuple, on_device: bool = False) -> dict:
    """One variant: ``scenario`` (a periodic box, slab or Taylor-Green vortex) of about n_target
    particles; ``on_device``: the box made on the device (``box_on_device``: no particle on the host)."""
    sc = get_scenario(scenario)
    side = max(7, round(n_target ** (1.0 / dim)))
    size = {"n_x": side, "n_y": side} if scenario == "slab" else {"n_side": side}
    p = resolve(sc.params, {"dim": dim, **size, **overrides})
    if not on_device:
        return time_setup(sc.setup(p), device=device, steps=steps, options=options, terms=terms)
    from warpsph.scenarios.box import box_domain

    setup = sc.setup({**p, "n_side": 2})  # the box's model and terms: they do not depend on its size
    model = setup.model.replace(terms=setup.model.terms + tuple(terms))
    mem0 = _memory(device)
    state = State.zeros(model.fields, side ** dim, device)
    counts = wp.vec3i(*([side] * dim + [1] * (3 - dim)))
    wp.launch(box_on_device, dim=state.count, device=device,
              inputs=[counts, wp.float64(p["dx"]), float(p["v_rms"]), seed_key(p["seed"]), state.x, state.v, state.pid])
    return time_state(model, state, box_domain(p), None, device=device, steps=steps, options=options, mem0=mem0,
                      neighbours=mean_neighbours(setup))


def time_setup(setup: Setup, *, device, steps: int, options: dict, terms: tuple = ()) -> dict:
    """Time steps of a set-up (its model with ``terms`` added), calibrated as a run is."""
    model = setup.model.replace(terms=setup.model.terms + tuple(terms))
    mem0 = _memory(device)
    state = State.from_numpy(model.fields, setup.particles, device)
    return time_state(model, state, setup.domain, setup.density, device=device, steps=steps, options=options,
                      mem0=mem0, neighbours=mean_neighbours(setup))


def time_state(model, state: State, domain, density, *, device, steps: int, options: dict, mem0: int,
               neighbours: float) -> dict:
    """Time steps of ``model`` from ``state`` (calibrated as a run is; ``density``: the set-up's
    initial density, None for the reference densities); ``mem0``: the pool's use before the state."""
    solver = Solver(model=model, state=state, domain=domain, device=device, **options)
    solver.calibrate(solver.lattice_calibration(), density)
    dt = min(model.dt_limits().values())
    solver.initialise(dt)
    taken = [0]

    def advance(count):
        solver.advance(dt, taken[0], count, time=0.0)
        taken[0] += count

    elapsed, builds = _time(advance, steps, device, lambda: solver.builds)
    solver.check()
    build_s, _ = _time(one_at_a_time(solver.rebuild), 3, device)
    return {"particles": state.count, "neighbours": neighbours, "s_per_step": elapsed,
            "builds_per_100_steps": builds, "s_per_build": build_s, "launches": solver.launches_per_step,
            "bytes_per_particle": (_memory(device) - mem0) / state.count,
            "peak_bytes_per_particle": (_peak(device) - mem0) / state.count,
            "held_bytes_per_particle": held_bytes(solver.state.storage, solver.grid, solver.grid._scratch,
                                                  solver.neighbours) / state.count}


def time_warp_example(n_target: int, *, device, steps: int) -> dict:
    """Warp's example_sph.py kernels on a 3D lattice of spacing h/3 with about n_target particles."""
    from warp.examples.core import example_sph as ex

    h = 1.0
    side = max(7, round(n_target ** (1 / 3)))
    g = (np.arange(side) + 0.5) * h / 3
    x0 = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T.astype(np.float32)
    n = len(x0)
    mass = 0.01 * h**3
    mem0 = _memory(device)
    x = wp.array(x0, dtype=wp.vec3, device=device)
    v = wp.zeros(n, dtype=wp.vec3, device=device)
    rho = wp.zeros(n, dtype=float, device=device)
    a = wp.zeros(n, dtype=wp.vec3, device=device)
    grid = wp.HashGrid(128, 128, 128, device=device)
    dens_norm = (315.0 * mass) / (64.0 * np.pi * h**9)
    press_norm = (-45.0 * mass) / (np.pi * h**6)
    visc_norm = (45.0 * 0.025 * mass) / (np.pi * h**6)
    dt, width = 0.01 * h, side * h / 3

    def step():
        grid.build(x, h)
        wp.launch(ex.compute_density, dim=n, inputs=[grid.id, x, rho, dens_norm, h], device=device)
        wp.launch(ex.get_acceleration, dim=n, inputs=[grid.id, x, v, rho, a, 20.0, 1.0, -0.1, press_norm, visc_norm, h],
                  device=device)
        wp.launch(ex.apply_bounds, dim=n, inputs=[x, v, -0.95, width, width, width], device=device)
        wp.launch(ex.kick, dim=n, inputs=[v, a, dt], device=device)
        wp.launch(ex.drift, dim=n, inputs=[x, v, dt], device=device)

    elapsed, _ = _time(one_at_a_time(step), steps, device)
    r = np.linalg.norm(np.array(np.meshgrid(*[np.arange(-4, 5)] * 3, indexing="ij")).reshape(3, -1).T / 3, axis=1)
    return {"particles": n, "neighbours": float(np.count_nonzero((r < h) & (r > 0))), "s_per_step": elapsed,
            "builds_per_100_steps": 100.0, "s_per_build": np.nan,  # its grid, at every step, inside the step
            "launches": 5, "bytes_per_particle": (_memory(device) - mem0) / n,
            "peak_bytes_per_particle": (_peak(device) - mem0) / n,
            "held_bytes_per_particle": held_bytes({"x": x, "v": v, "rho": rho, "a": a}) / n}


def bench_render(n: int = 100_000, frames: int = 100, size=(1280, 720), log=print) -> float:
    """Seconds to render ``frames`` frames of ``n`` particles (3D, moving) to an MP4 of ``size``."""
    from warpsph.domain import Domain
    from warpsph.io import H5MDWriter
    from warpsph.render import render
    from warpsph.model import CORE_FIELDS

    rng = np.random.default_rng(0)
    x0 = rng.uniform(0, 1, (n, 3)).astype(np.float32)
    with tempfile.TemporaryDirectory() as out:
        path = f"{out}/synthetic.h5"
        w = H5MDWriter(path, parameters={}, meta={"version": "bench", "scenario": "synthetic"},
                       domain=Domain((0, 0, 0), (1, 1, 1), (True, True, True)), dim=3, mass=np.ones(n, np.float32),
                       fields=[f for f in CORE_FIELDS if f.output])
        for k in range(frames):
            v = np.stack([np.sin(2 * np.pi * (x0[:, 1] + 0.01 * k))] * 3, axis=1).astype(np.float32)
            host = {"x": (x0 + 0.001 * k * v) % 1, "v": v, "rho": np.ones(n, np.float32), "p": np.zeros(n, np.float32),
                    "n": np.ones(n, np.float32), "phase": np.zeros(n, np.int32),
                    "pid": np.arange(n, dtype=np.int32)}
            w.write_frame(k, 0.01 * k, host)
        w.close(complete=True)
        t0 = time.perf_counter()
        render(path, f"{out}/movie.mp4", size=size)
        elapsed = time.perf_counter() - t0
    log(f"render: {frames} frames of {n} particles at {size[0]}x{size[1]} to MP4 in {elapsed:.1f} s")
    return elapsed


def alternating(cases: dict, *, device, steps: int, repeats: int) -> tuple:
    """({case: ns per particle-step of each repeat}, {case: particles}) of ``time_setup`` on each
    case's (set-up, extra terms), sorted and with CUDA graphs, the cases taken in turn ``repeats``
    times (so that a drift of the device's clock reaches each alike)."""
    times, particles = {name: [] for name in cases}, {}
    for _ in range(repeats):
        for name, (setup, terms) in cases.items():
            r = time_setup(setup, device=device, steps=steps, options=GRAPH, terms=terms)
            times[name].append(r["s_per_step"] / r["particles"] * 1e9)
            particles[name] = r["particles"]
    return times, particles


def bench_solids(*, device, n_diameter: int = 80, steps: int = 200, repeats: int = 3, out: str | None = None,
                 log=print) -> dict:
    """ns per particle-step of the cylinder array at ``n_diameter`` particles per diameter (the
    walls of a body, the body force, the transport velocity) against a periodic 2D fluid box of as
    many particles with the same fluid terms, both sorted and with CUDA graphs, alternating
    ``repeats`` times (the medians are reported); written to ``out`` (JSON) with its provenance."""
    from warpsph.provenance import commit, device_name
    from warpsph.studies import write_json

    device = wp.get_device(device)
    cyl = get_scenario("cylinder_array")
    cylinders = cyl.setup(resolve(cyl.params, {"n_diameter": n_diameter}))
    side = round(np.sqrt(len(cylinders.particles["x"])))
    box = get_scenario("box").setup(resolve(get_scenario("box").params, {"n_side": side}))
    fluid_terms = tuple(t for t in cylinders.model.terms if t.name not in ("walls",) + tuple(x.name for x in box.model.terms))
    times, particles = alternating({"cylinders": (cylinders, ()), "box": (box, fluid_terms)}, device=device,
                                   steps=steps, repeats=repeats)
    median = {name: float(np.median(t)) for name, t in times.items()}
    table = {"benchmark": "solids", "commit": commit(), "date": time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime()),
             "device": str(device), "device_name": device_name(device),
             "parameters": {"n_diameter": n_diameter, "steps": steps, "repeats": repeats,
                            "box_terms": [t.name for t in box.model.terms + fluid_terms]},
             "particles": particles, "ns_per_particle_step": times, "median": median,
             "ratio": median["cylinders"] / median["box"]}
    log(f"cylinder array, {n_diameter} per diameter ({table['particles']['cylinders']} particles): "
        f"{median['cylinders']:.2f} ns per particle-step; fluid box of {table['particles']['box']}: "
        f"{median['box']:.2f} ns; ratio {table['ratio']:.3f} ({device_name(device)}, median of {repeats})")
    if out:
        write_json(out, table)
    return table


# a member of the wall-drop ensemble: 72 x 32, a drop of 1.2e-4 m at 90 degrees, cosine shape, nu = 1e-6, kB T 1e-15 J
WALL_DROP_MEMBER = {"kT": 1e-15, "shape": "cosine", "theta0": 90.0, "n_y": 32, "nu": 1e-6, "drop_radius": 1.2e-4}
# batched ensembles against one large system of the same terms: (scenario, member overrides, the large
# system's overrides as a function of the member count: about as many particles)
ENSEMBLES = {
    "thermal_box": ("thermal_box", {"n_side": 64}, lambda k: {"n_side": round(64 * k ** 0.5)}),
    "wall_drop": ("wall_drop", WALL_DROP_MEMBER, lambda k: {**WALL_DROP_MEMBER, "n_x": 72 * k // 4, "n_y": 32 * 4,
                                                             "drop_radius": 4 * 1.2e-4}),
}


def bench_ensemble(case: str, *, members: int, device, steps: int = 100, repeats: int = 3, out: str | None = None,
                   log=print) -> dict:
    """Throughput of a batched ensemble (``members`` runs of ``case``, ENSEMBLES, seeds 1 ...,
    in the same launches) against one large system of about as many particles with the same
    terms, both sorted and with CUDA graphs, alternating ``repeats`` times (medians reported); to
    ``out`` (JSON) with its provenance. The ratio is the batch's time per particle-step over the
    one system's; the target is at most 1.5."""
    from warpsph.provenance import commit, device_name
    from warpsph.studies import write_json

    if not (isinstance(members, int) and members >= 2):
        raise ParameterError(f"--members {members!r}: allowed: an integer >= 2")
    device = wp.get_device(device)
    name, overrides, large = ENSEMBLES[case]
    sc = get_scenario(name)
    seeds = list(range(1, members + 1))
    times, particles = alternating(
        {"ensemble": (batch([sc.setup(resolve(sc.params, {**overrides, "seed": s})) for s in seeds], seeds), ()),
         "one": (sc.setup(resolve(sc.params, large(members))), ())}, device=device, steps=steps, repeats=repeats)
    median = {name: float(np.median(t)) for name, t in times.items()}
    table = {"benchmark": "ensemble", "commit": commit(), "date": time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime()),
             "device": str(device), "device_name": device_name(device),
             "parameters": {"case": case, "members": members, "member": overrides, "one": large(members),
                            "steps": steps, "repeats": repeats},
             "particles": particles, "ns_per_particle_step": times, "median": median,
             "ratio": median["ensemble"] / median["one"]}
    log(f"{members} x {case} ({particles['ensemble']} particles): {median['ensemble']:.2f} ns per particle-step; "
        f"one system of {particles['one']}: {median['one']:.2f} ns; ratio {table['ratio']:.2f} "
        f"({device_name(device)}, median of {repeats})")
    if out:
        write_json(out, table)
    return table


def bench(sizes, *, dim: int, device, steps: int, variants, poiseuille: bool, log=print, out: str | None = None,
          on_device: bool = False) -> list:
    """Print and return the timings (written to ``out``, JSON, with their provenance); optionally
    time the default 2D Poiseuille run to t = 1 s. ``on_device``: the boxes made on the device.
    Memory per particle: on CUDA the pool's use after the variant and its high-water mark
    (``_peak``); on any device the arrays the solver holds (``held_bytes``)."""
    from warpsph.provenance import commit, device_name
    from warpsph.studies import write_json

    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise ParameterError(f"--variants: {', '.join(unknown)} unknown; allowed: {', '.join(VARIANTS)}")
    if on_device and any(VARIANTS[v][1] != "box" for v in variants):
        raise ParameterError("--on-device makes the box only; not the scenarios of "
                             + ", ".join(f"{v} ({VARIANTS[v][1]})" for v in variants if VARIANTS[v][1] != "box"))

    device = wp.get_device(device)
    log(f"device {device} ({device.name}); periodic {dim}D box, quintic kernel (support 3 dx); "
        f"baseline: Warp's example_sph.py kernels (3D)")
    log(f"{'variant':<26} {'N':>9} {'nbrs':>5} {'ms/step':>9} {'ns/particle-step':>16} {'interactions/s':>14} "
        f"{'builds/100 steps':>16} {'ms/build':>8} {'launches':>8} {'B/particle':>10} {'speed-up':>8}")
    rows = []
    for n in sizes:
        base = time_warp_example(int(n), device=device, steps=steps) if dim == 3 else None
        todo = ([("warp example", base)] if base else []) + [(v, None) for v in variants]
        for name, r in todo:
            if r is None:
                options, scenario, overrides, terms = VARIANTS[name]
                r = time_warpsph(int(n), dim=dim, device=device, steps=steps, options=options, scenario=scenario,
                                 overrides=overrides, terms=terms, on_device=on_device)
            ns = r["s_per_step"] / r["particles"] * 1e9
            speedup = (base["s_per_step"] / base["particles"]) / (r["s_per_step"] / r["particles"]) if base else np.nan
            between = r["s_per_step"] - r["builds_per_100_steps"] / 100 * np.nan_to_num(r["s_per_build"])
            r.update(variant=name, ns_per_particle_step=ns, speedup=speedup, ns_between_builds=between / r["particles"] * 1e9,
                     interactions_per_s=2 * r["particles"] * r["neighbours"] / r["s_per_step"])
            rows.append(r)
            log(f"{name:<26} {r['particles']:>9d} {r['neighbours']:>5.0f} {r['s_per_step'] * 1e3:>9.3f} {ns:>16.2f} "
                f"{r['interactions_per_s']:>14.3e} {r['builds_per_100_steps']:>16.1f} {r['s_per_build'] * 1e3:>8.3f} "
                f"{r['launches']:>8d} "
                f"{r['bytes_per_particle']:>10.0f} {speedup:>8.2f}")
            log(f"{'':<26} between list builds {r['ns_between_builds']:.2f} ns per particle-step; per particle "
                f"{r['held_bytes_per_particle']:.0f} B held in arrays, {r['peak_bytes_per_particle']:.0f} B at the "
                f"pool's peak (CUDA)")
    if poiseuille:
        with tempfile.TemporaryDirectory() as tmp:
            res = run(get_scenario("poiseuille"), {}, out_dir=tmp, device=str(device), quiet=True, log=lambda *_: None)
        log(f"default 2D Poiseuille to t = 1 s: {res.steps} steps in {res.wall_time:.2f} s "
            f"(steady-state L2 error {res.results['l2_error'][-1]:.2e})")
    if out:
        write_json(out, {"benchmark": "box", "commit": commit(), "date": time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime()),
                         "device": str(device), "device_name": device_name(device),
                         "parameters": {"dim": dim, "sizes": list(sizes), "steps": steps, "variants": list(variants),
                                        "on_device": on_device},
                         "rows": rows})
    return rows
