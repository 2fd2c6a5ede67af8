"""Strong and weak scaling of the slab decomposition (``warpsph.parallel.halo``), one device per rank.

    python -m bench.scaling --ranks 1,2,4,8 --mode strong --n-side 128 --dim 3 --steps 50
    python -m bench.scaling --ranks 1,2,4,8 --mode weak --n-side 128 --dim 3 --steps 50

For each rank count P it runs ``mpirun -n P`` (``parallel.mpirun_command``) of this module's
worker on the periodic ``box`` scenario (random velocities, v_rms = 1e-4 m/s): strong, the
n_side^dim box on every P; weak, P boxes side by side along x (n_side^dim particles per rank).
Each rank takes ``cuda:<local rank>`` when CUDA is present, else the CPU. A row gives the wall
time per step (after warm-up steps that compile and build), device-ns per particle-step
(P x wall time / particles), and the parallel efficiency against the first row: t_1 / (P t_P) strong, t_1 / t_P weak. Slabs are cut
along x, so P is at most n_side / (3.3 h / dx) per box along x.
"""

import argparse
import subprocess
import sys
import time

import numpy as np


def worker(args):
    """One timing on the ranks of this mpirun; rank 0 prints 'RESULT ranks particles s/step'."""
    import warp as wp

    from warpsph.domain import Domain
    from warpsph.parallel.launch import world
    from warpsph.params import resolve
    from warpsph.startup import start
    from warpsph.schedule import choose_dt
    from warpsph.scenarios import get_scenario

    wp.config.quiet = True
    wp.config.log_level = wp.LOG_WARNING
    comm = world()
    ranks = comm.Get_size()
    sc = get_scenario("box")
    setup = sc.setup(resolve(sc.params, {"dim": args.dim, "n_side": args.n_side}))
    if args.mode == "weak":  # P copies of the box along x
        side = setup.domain.hi[0] - setup.domain.lo[0]
        p = setup.particles
        p["x"] = np.concatenate([p["x"] + np.array([k * side, 0.0, 0.0]) for k in range(ranks)])
        p["v"] = np.concatenate([p["v"]] * ranks)
        d = setup.domain
        setup.domain = Domain(lo=d.lo, hi=(d.lo[0] + ranks * side,) + tuple(d.hi[1:]), periodic=d.periodic)
    dt, _ = choose_dt(setup)
    solver = start(setup, args.device, comm=comm, split_axis=0)
    solver.initialise(dt)
    warm = solver.list_schedule(dt)[0]  # warm-up over one check interval of the list, compilation included
    solver.advance(dt, 0, warm)
    wp.synchronize_device(solver.device)
    comm.Barrier()
    t0 = time.perf_counter()
    solver.advance(dt, warm, args.steps)
    wp.synchronize_device(solver.device)
    comm.Barrier()
    seconds = (time.perf_counter() - t0) / args.steps
    solver.check()
    if comm.Get_rank() == 0:
        print(f"RESULT {ranks} {len(setup.particles['x'])} {seconds:.6e}", flush=True)


def driver(args):
    from warpsph.parallel.launch import mpirun_command

    rows = []
    print(f"{args.mode} scaling, box {args.dim}D, n_side {args.n_side}{' per rank' if args.mode == 'weak' else ''}, "
          f"{args.steps} steps")
    print(f"{'ranks':>5} {'particles':>10} {'s/step':>10} {'device-ns/particle-step':>24} {'efficiency':>10}")
    for ranks in (int(r) for r in args.ranks.split(",")):
        cmd = mpirun_command(ranks) + [sys.executable, "-m", "bench.scaling", "--worker", "--mode", args.mode,
                                       "--dim", str(args.dim), "--n-side", str(args.n_side),
                                       "--steps", str(args.steps)] + (["--device", args.device] if args.device else [])
        out = subprocess.run(cmd, capture_output=True, text=True)
        lines = [line.split() for line in out.stdout.splitlines() if line.startswith("RESULT")]
        if out.returncode != 0 or not lines:
            print(f"{ranks:>5} failed:\n{out.stdout}{out.stderr}", file=sys.stderr)
            return 1
        _, p, n, s = lines[-1]
        p, n, s = int(p), int(n), float(s)
        rows.append((p, s))
        p1, s1 = rows[0]
        eff = (s1 * p1) / (s * p) if args.mode == "strong" else s1 / s
        print(f"{p:>5} {n:>10} {s:>10.3e} {s * 1e9 / n * p:>24.3g} {eff:>10.2f}", flush=True)
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench.scaling", description=__doc__.splitlines()[0])
    parser.add_argument("--ranks", default="1,2", help="comma-separated rank counts")
    parser.add_argument("--mode", choices=("strong", "weak"), default="strong")
    parser.add_argument("--dim", type=int, choices=(2, 3), default=3)
    parser.add_argument("--n-side", type=int, default=32, help="particles along each side of the (per-rank) box")
    parser.add_argument("--steps", type=int, default=50, help="timed steps")
    parser.add_argument("--device", default=None, help="cpu or cuda (default: cuda:<local rank> when present)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    return worker(args) if args.worker else driver(args)


if __name__ == "__main__":
    sys.exit(main())
