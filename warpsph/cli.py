"""The ``warpsph`` command line: run, list, info, render, bench, validate."""

import argparse
import sys

import numpy as np

from warpsph.params import ParameterError, parse_assignments, read_toml


def setup_file_scenario(path: str, name: str, header: dict):
    """The built-in scenario a set-up file names; for a scenario of one's own, an error that says
    where it was defined and how to run it again."""
    from warpsph.scenarios import get_scenario

    if "defined_in" not in header:
        return get_scenario(name)
    raise ParameterError(f"set-up file {path!r}: scenario {name!r} is not one of warpsph's; it was defined in "
                         f"{header['defined_in']}: run it again from Python, warpsph.run.run(<that Scenario>, "
                         f"warpsph.params.read_toml({path!r})[1])")


def cmd_run(args) -> int:
    """``run``: on one device; over MPI ranks when started by mpirun (``--ranks N`` re-launches
    under it); ``--ensemble N``: N realisations, one batch on the device (a batch per rank under mpirun)."""
    from warpsph.parallel.launch import launched_ranks, relaunch, world
    from warpsph.run import run
    from warpsph.scenarios import get_scenario

    if args.scenario.endswith(".toml"):  # a set-up file: the scenario and its parameters, then --set on top
        name, overrides, header = read_toml(args.scenario)
        scenario = setup_file_scenario(args.scenario, name, header)
        overrides.update(parse_assignments(args.set))
    else:
        scenario = get_scenario(args.scenario)
        overrides = parse_assignments(args.set)
    split = None if args.split_axis is None else "xyz".index(args.split_axis)
    if args.ranks is not None and args.ranks < 1:
        raise ParameterError(f"--ranks {args.ranks}: allowed: an integer >= 1")
    if args.ranks is not None and not launched_ranks():
        return relaunch(args.ranks, args.argv)
    comm = world() if launched_ranks() else None
    if comm is not None and args.ranks is not None and args.ranks != comm.Get_size():
        raise ParameterError(f"--ranks {args.ranks} under an mpirun of {comm.Get_size()} ranks; allowed: "
                             f"--ranks {comm.Get_size()} or no --ranks")
    if args.ensemble is not None:
        from warpsph.parallel.ensemble import ensemble

        if args.restart or args.stop_step is not None or args.movie:
            raise ParameterError("--ensemble runs whole realisations: no --restart, --stop-step or --movie")
        summary = ensemble(scenario, overrides, comm=comm, realisations=args.ensemble, out_dir=args.out,
                           device=args.device, quiet=args.quiet, search=args.search)
        for key, (mean, err) in (summary or {}).items():
            print(f"{key}: {np.array2string(np.asarray(mean), precision=5)} +- "
                  f"{np.array2string(np.asarray(err), precision=2)}")
        return 0
    res = run(scenario, overrides, out_dir=args.out, device=args.device, restart=args.restart, quiet=args.quiet,
              checkpoint_every=args.checkpoint_every, stop_step=args.stop_step, comm=comm, split_axis=split,
              search=args.search)
    if comm is None or comm.Get_rank() == 0:
        print(f"wrote {res.path}")
        if args.movie:
            from warpsph.render import render

            movie = res.path[:-3] + ".mp4"
            render(res.path, movie, **scenario.view)
            print(f"wrote {movie}")
        for key, value in res.results.items():
            print(f"{key}: {np.array2string(np.asarray(value), precision=5) if np.ndim(value) else value}")
        for check in res.checks:
            print(check.line())
    return 0


def cmd_list(args) -> int:
    from warpsph.scenarios import SCENARIOS

    for name, sc in sorted(SCENARIOS.items()):
        print(f"{name}: {sc.doc}")
        for pname, p in sc.params.items():
            unit = f" [{p.unit}]" if p.unit else ""
            print(f"    {pname} = {p.default!r}{unit}  {p.doc}; {p.allowed()}")
    return 0


def cmd_bench(args) -> int:
    from warpsph.bench import bench, bench_render

    if args.render:
        bench_render()
        return 0
    if args.solids:
        from warpsph.bench import bench_solids

        bench_solids(device=args.device, n_diameter=args.solids, steps=args.steps, out=args.out)
        return 0
    if args.ensemble:
        from warpsph.bench import bench_ensemble

        bench_ensemble(args.ensemble, members=args.members, device=args.device, steps=args.steps, out=args.out)
        return 0
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    bench(sizes, dim=args.dim, device=args.device, steps=args.steps, variants=args.variants.split(","),
          poiseuille=args.poiseuille, out=args.out, on_device=args.on_device)
    return 0


def cmd_render(args) -> int:
    from warpsph.render import render

    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        raise ParameterError(f"--size {args.size!r}: expected WIDTHxHEIGHT, e.g. 1280x720") from None
    written = render(args.run, args.out, color=args.color, size=(w, h), fps=args.fps, frames=args.frames,
                     camera=args.camera)
    print(f"wrote {args.out} ({len(written) if not args.out.endswith(('.mp4', '.gif')) else 1} file(s))")
    return 0


def cmd_info(args) -> int:
    from warpsph.info import describe

    print(describe(args.run))
    return 0


def cmd_validate(args) -> int:
    from warpsph.studies import STUDIES, draw, run_study

    if args.study not in STUDIES:
        raise ParameterError(f"unknown study {args.study!r}; available: {', '.join(sorted(STUDIES))}")
    if args.chart_only:
        draw(args.study, args.out)
        return 0
    run_study(args.study, args.out, args.device or "cpu", settings=args.set, work=args.work)
    return 0


def cmd_docs(args) -> int:
    from warpsph import docs

    return docs.main((["--check"] if args.check else []) + ["--root", args.root])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="warpsph", description="stochastic SPH for multiphase flow, in Warp")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--verbose", action="store_true", help="also show Warp's line for every module it loads")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scenario", parents=[common])
    p.add_argument("scenario", help="a scenario's name, or a TOML set-up file (NAME.toml, as every run writes)")
    p.add_argument("--device", default=None, help="cpu, cuda or cuda:N (default: Warp's preferred device)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--out", default="runs", help="output folder (default: runs)")
    p.add_argument("--restart", default=None, help="continue from this checkpoint file")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--checkpoint-every", type=int, default=1000, help="steps between checkpoints (default 1000)")
    p.add_argument("--movie", action="store_true", help="render NAME.mp4 at the end (the scenario's default view)")
    p.add_argument("--stop-step", type=int, default=None,
                   help="stop after this step, resumable from the checkpoint (e.g. a job's time limit)")
    p.add_argument("--ranks", type=int, default=None,
                   help="MPI ranks, one slab of the domain each (re-launches under mpirun -n N)")
    p.add_argument("--split-axis", choices=("x", "y", "z"), default=None,
                   help="axis cut into slabs with --ranks (default: the longest)")
    p.add_argument("--ensemble", type=int, default=None, metavar="N",
                   help="N independent realisations (seeds seed, seed+1, ...) advanced together in the same "
                        "launches (with --ranks: a batch of consecutive members per rank); writes "
                        "NAME.ensemble.h5 with the mean and standard error of the results")
    p.add_argument("--search", choices=("lists", "cells"), default="lists",  # kernels.passes.SEARCHES
                   help="neighbour search: Verlet lists (default), or cells, list-free (the same numbers bit for "
                        "bit, about a seventh of the memory; one device)")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("render", parents=[common], help="render a run's frames to a movie or PNGs, off-screen")
    p.add_argument("run", help="the run's H5MD file")
    p.add_argument("--out", default="movie.mp4", help="movie.mp4, movie.gif or a folder for PNG frames")
    p.add_argument("--color", default="velocity", help="velocity, phase, density, concentration or pressure")
    p.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT in pixels")
    p.add_argument("--fps", type=int, default=10)
    p.add_argument("--frames", default=None, help="START:STOP, frame indices (default: all)")
    p.add_argument("--camera", default=None, help="xy, xz, yz or iso (default: xy in 2D, iso in 3D)")
    p.set_defaults(func=cmd_render)
    p = sub.add_parser("info", parents=[common], help="what a run file holds and whether it is complete")
    p.add_argument("run")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("list", parents=[common], help="scenarios and their parameters")
    p.set_defaults(func=cmd_list)
    p = sub.add_parser("bench", parents=[common], help="time steps of a periodic box")
    p.add_argument("--device", default=None)
    p.add_argument("--dim", type=int, default=3, choices=(2, 3))
    p.add_argument("--sizes", default="1e4,1e5", help="comma-separated particle counts")
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--variants", default="plain,reorder,reorder+graph",
                   help="comma-separated: plain, reorder, reorder+graph, noise+graph")
    p.add_argument("--poiseuille", action="store_true", help="also time the default 2D Poiseuille run")
    p.add_argument("--on-device", action="store_true",
                   help="make the boxes on the device, no particle on the host (the variants of the box)")
    p.add_argument("--render", action="store_true", help="time rendering 100 frames of 1e5 particles at 1280x720 instead")
    p.add_argument("--solids", type=int, default=0, metavar="N",
                   help="time the cylinder array at N particles per diameter against a fluid box of as many instead")
    p.add_argument("--ensemble", choices=("thermal_box", "wall_drop"), default=None,
                   help="time a batched ensemble of --members runs against one system of as many particles instead")
    p.add_argument("--members", type=int, default=256, help="with --ensemble: its members (default 256)")
    p.add_argument("--out", default=None, help="write the timings there (JSON, with their provenance)")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("validate", parents=[common], help="run a validation study and draw its chart")
    p.add_argument("study", help="channel-convergence, fdt-timestep, ... (warpsph.studies.STUDIES)")
    p.add_argument("--out", default="docs/figures", help="folder for the PNG (default: docs/figures)")
    p.add_argument("--device", default=None)
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="change a study parameter (a number, true/false, comma-separated numbers or text)")
    p.add_argument("--work", default=None, metavar="DIR",
                   help="keep the study's runs in DIR/STUDY.DEVICE: a rerun reads the complete ones back and "
                        "continues the stopped ones from their checkpoints (default: temporary folders)")
    p.add_argument("--chart-only", action="store_true", help="redraw the chart from OUT/STUDY.<device>.json")
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("docs", parents=[common], help="make the tables of measured numbers in README.md and docs/ "
                       "from the stored results (docs/figures, bench/results)")
    p.add_argument("--check", action="store_true", help="only say which pages are out of date (exit 1 if any)")
    p.add_argument("--root", default=".", help="the repository (default: here)")
    p.set_defaults(func=cmd_docs)
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv)
    args.argv = argv
    import warp as wp

    wp.config.quiet = not args.verbose  # no start-up banner
    # no line per loaded module unless --verbose; warnings and errors still print
    wp.config.log_level = wp.LOG_INFO if args.verbose else wp.LOG_WARNING
    try:
        return args.func(args)
    except (ParameterError, ValueError, RuntimeError) as exc:
        print(f"warpsph: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
