"""The ``warpsph`` command line: run, list, info, render, bench, validate."""

import argparse
import sys

from warpsph.params import ParameterError, parse_assignments


def cmd_run(args) -> int:
    from warpsph.run import run
    from warpsph.scenarios import get_scenario

    scenario = get_scenario(args.scenario)
    overrides = parse_assignments(args.set)
    res = run(scenario, overrides, out_dir=args.out, device=args.device, restart=args.restart, quiet=args.quiet,
              checkpoint_every=args.checkpoint_every)
    print(f"wrote {res.path}")
    if args.movie:
        from warpsph.render import render

        movie = res.path[:-3] + ".mp4"
        render(res.path, movie, **scenario.view)
        print(f"wrote {movie}")
    for key, value in res.results.items():
        print(f"{key}: {value}")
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
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    bench(sizes, dim=args.dim, device=args.device, steps=args.steps, variants=args.variants.split(","),
          poiseuille=args.poiseuille)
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
    from warpsph.studies import run_study

    run_study(args.study, args.out, args.device or "cpu")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="warpsph", description="stochastic SPH for multiphase flow, in Warp")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scenario")
    p.add_argument("scenario")
    p.add_argument("--device", default=None, help="cpu, cuda or cuda:N (default: Warp's preferred device)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--out", default="runs", help="output folder (default: runs)")
    p.add_argument("--restart", default=None, help="continue from this checkpoint file")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--checkpoint-every", type=int, default=1000, help="steps between checkpoints (default 1000)")
    p.add_argument("--movie", action="store_true", help="render NAME.mp4 at the end (the scenario's default view)")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("render", help="render a run's frames to a movie or PNGs, off-screen")
    p.add_argument("run", help="the run's H5MD file")
    p.add_argument("--out", default="movie.mp4", help="movie.mp4, movie.gif or a folder for PNG frames")
    p.add_argument("--color", default="velocity", help="velocity, phase, density, concentration or pressure")
    p.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT in pixels")
    p.add_argument("--fps", type=int, default=10)
    p.add_argument("--frames", default=None, help="START:STOP, frame indices (default: all)")
    p.add_argument("--camera", default=None, help="xy, xz, yz or iso (default: xy in 2D, iso in 3D)")
    p.set_defaults(func=cmd_render)
    p = sub.add_parser("info", help="what a run file holds and whether it is complete")
    p.add_argument("run")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("list", help="scenarios and their parameters")
    p.set_defaults(func=cmd_list)
    p = sub.add_parser("bench", help="time steps of a periodic box")
    p.add_argument("--device", default=None)
    p.add_argument("--dim", type=int, default=3, choices=(2, 3))
    p.add_argument("--sizes", default="1e4,1e5", help="comma-separated particle counts")
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--variants", default="plain,reorder,reorder+graph",
                   help="comma-separated: plain, reorder, reorder+graph, noise+graph")
    p.add_argument("--poiseuille", action="store_true", help="also time the default 2D Poiseuille run")
    p.add_argument("--render", action="store_true", help="time rendering 100 frames of 1e5 particles at 1280x720 instead")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("validate", help="run a validation study and draw its chart")
    p.add_argument("study", help="channel-convergence, fdt-timestep, ...")
    p.add_argument("--out", default="docs/figures", help="folder for the PNG (default: docs/figures)")
    p.add_argument("--device", default=None)
    p.set_defaults(func=cmd_validate)
    args = parser.parse_args(argv)
    import warp as wp

    wp.config.quiet = True  # no kernel-compilation chatter; errors still print
    try:
        return args.func(args)
    except (ParameterError, ValueError, RuntimeError) as exc:
        print(f"warpsph: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
