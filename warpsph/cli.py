"""The ``warpsph`` command line: run, plan, list, info, render, bench, validate.

Every option's value is checked by its kind (warpsph.options) and every parameter by its Param
before any work; a bad one exits with status 2 and one line on stderr that names it, its value
and what is allowed. Ctrl-C stops a run at the end of its chunk of steps, with its checkpoint,
and prints the command that continues it (exit status 130).
"""

import argparse
import os
import re
import sys
import tempfile

import numpy as np

from warpsph.options import MOVIES, Count, Counts, Device, Folder, Frames, InputFile, OutputFile, Pixels
from warpsph.params import ParameterError, parse_assignments, read_toml, resolve

CUDA_DRIVER_MISSING = "Could not find or load the NVIDIA CUDA driver"  # Warp's warning on a machine without a GPU


class Parser(argparse.ArgumentParser):
    """argparse, with one line on stderr for a bad command line (exit status 2)."""

    def error(self, message):
        message = re.sub(r"^argument ([^:]+): (?=')", r"\1 ", message)  # a kind's message: the option, then its text
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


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
    from warpsph.run import check_search, run
    from warpsph.scenarios import get_scenario

    if args.scenario.endswith(".toml"):  # a set-up file: the scenario and its parameters, then --set on top
        name, overrides, header = read_toml(args.scenario)
        scenario = setup_file_scenario(args.scenario, name, header)
        overrides.update(parse_assignments(args.set))
    else:
        scenario = get_scenario(args.scenario)
        overrides = parse_assignments(args.set)
    split = None if args.split_axis is None else "xyz".index(args.split_axis)
    if args.ranks is not None and not launched_ranks():  # what can be checked before mpirun starts the ranks
        resolve(scenario.params, overrides)
        check_search(args.search, args.ranks)
        cores = len(os.sched_getaffinity(0))
        if args.ranks > cores and not args.oversubscribe:
            raise ParameterError(f"--ranks {args.ranks}: this machine has {cores} cores; allowed: 1 to {cores}, or "
                                 "--oversubscribe for more ranks than cores (each then runs slower)")
        return relaunch(args.ranks, args.argv)
    comm = world() if launched_ranks() else None
    if comm is not None and args.ranks is not None and args.ranks != comm.Get_size():
        raise ParameterError(f"--ranks {args.ranks} under an mpirun of {comm.Get_size()} ranks; allowed: "
                             f"--ranks {comm.Get_size()} or no --ranks")
    if args.ensemble is not None:
        from warpsph.ensemble import ensemble

        if args.restart or args.stop_step is not None or args.movie:
            raise ParameterError("--ensemble runs whole realisations: no --restart, --stop-step or --movie")
        summary = ensemble(scenario, overrides, comm=comm, realisations=args.ensemble, out_dir=args.out,
                           device=args.device, quiet=args.quiet, search=args.search, overwrite=args.overwrite)
        for key, (mean, err) in (summary or {}).items():
            print(f"{key}: {np.array2string(np.asarray(mean), precision=5)} +- "
                  f"{np.array2string(np.asarray(err), precision=2)}")
        return 0
    res = run(scenario, overrides, out_dir=args.out, device=args.device, restart=args.restart, quiet=args.quiet,
              checkpoint_every=args.checkpoint_every, stop_step=args.stop_step, comm=comm, split_axis=split,
              search=args.search, overwrite=args.overwrite)
    if comm is None or comm.Get_rank() == 0:
        print(f"wrote {res.path}")
        if args.movie:
            from warpsph.render import beside, render

            movie = beside(res.path)
            render(res.path, movie, **scenario.view)
            print(f"wrote {movie}")
        for key, value in res.results.items():
            print(f"{key}: {np.array2string(np.asarray(value), precision=5) if np.ndim(value) else value}")
        for check in res.checks:
            print(check.line())
    return 0


def cmd_plan(args) -> int:
    """``plan``: the kernels of one step of a scenario's model in the order they run (warpsph.plan)."""
    from warpsph.scenarios import get_scenario

    scenario = get_scenario(args.scenario)
    setup = scenario.setup(resolve(scenario.params, parse_assignments(args.set)))
    print(setup.model.plan.describe(scenario.name))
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
    bench(args.sizes, dim=int(args.dim), device=args.device, steps=args.steps, variants=args.variants.split(","),
          poiseuille=args.poiseuille, out=args.out, on_device=args.on_device)
    return 0


def cmd_render(args) -> int:
    """``render``: to ``--out``, by default RUN.mp4 beside the run; an earlier rendering there only
    with ``--overwrite``."""
    import glob

    from warpsph.render import beside, render

    out = args.out or beside(args.run)
    if not args.overwrite and (os.path.isfile(out) or glob.glob(os.path.join(out, "frame_*.png"))):
        raise ParameterError(f"--out {out}: holds an earlier rendering; allowed: --overwrite to replace it, or "
                             "another --out")
    written = render(args.run, out, color=args.color, size=args.size, fps=args.fps, frames=args.frames,
                     camera=args.camera)
    print(f"wrote {out} ({len(written) if not out.endswith(MOVIES) else 1} file(s))")
    return 0


def cmd_info(args) -> int:
    from warpsph.info import describe

    print(describe(args.run))
    return 0


def cmd_validate(args) -> int:
    from warpsph.studies import draw, get_study, run_study

    get_study(args.study)
    if args.chart_only:
        draw(args.study, args.out)
        return 0
    run_study(args.study, args.out, args.device or "cpu", settings=args.set, work=args.work)
    return 0


def cmd_docs(args) -> int:
    from warpsph import docs

    return docs.main((["--check"] if args.check else []) + ["--root", args.root])


def start_warp(verbose: bool):
    """Warp initialised: its banner and a line per loaded module only when ``verbose``, and then
    too its warning that there is no CUDA driver (a machine without a GPU); other warnings and
    errors always."""
    import warp as wp

    wp.config.quiet = not verbose
    wp.config.log_level = wp.LOG_INFO if verbose else wp.LOG_WARNING
    if verbose:
        wp.init()
        return
    with tempfile.TemporaryFile() as caught:  # the warning comes from Warp's C++ code: fd 2 itself
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(caught.fileno(), 2)
        try:
            wp.init()
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        caught.seek(0)
        lines = caught.read().decode(errors="replace").splitlines(keepends=True)
    sys.stderr.write("".join(line for line in lines if CUDA_DRIVER_MISSING not in line))


def check_device(name: str | None):
    """``--device``: one of this machine's Warp devices."""
    import warp as wp

    names = [str(d) for d in wp.get_devices()]
    if name is not None and name not in names and not (name == "cuda" and wp.get_cuda_device_count() > 0):
        raise ParameterError(f"--device {name!r}: not on this machine; allowed: {', '.join(names)}")


def stopped(interrupted) -> str:
    """The line that a run stopped by Ctrl-C prints: where it stopped and how it continues."""
    from warpsph.info import continue_command

    first = interrupted.results[0]
    how = (continue_command(first.path) if len(interrupted.results) == 1
           else "an ensemble runs whole: run it again (--overwrite)")
    return f"warpsph: stopped by Ctrl-C at step {first.steps}, checkpoint {first.checkpoint}; continue: {how}"


def add_run(sub, common):
    """The ``run`` subcommand and its options."""
    p = sub.add_parser("run", help="run a scenario", parents=[common])
    p.add_argument("scenario", help="a scenario's name, or a TOML set-up file (NAME.toml, as every run writes)")
    p.add_argument("--device", type=Device(), default=None,
                   help="cpu, cuda or cuda:N (default: Warp's preferred device)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--out", type=Folder(), default="runs", help="output folder (default: runs; made if missing)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the results of an earlier run of the scenario in --out (without it: refused)")
    p.add_argument("--restart", type=InputFile(), default=None, help="continue from this checkpoint file")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--checkpoint-every", type=Count(1), default=1000, help="steps between checkpoints (default 1000)")
    p.add_argument("--movie", action="store_true", help="render NAME.mp4 at the end (the scenario's default view)")
    p.add_argument("--stop-step", type=Count(1), default=None,
                   help="stop after this step, resumable from the checkpoint (e.g. a job's time limit)")
    p.add_argument("--ranks", type=Count(1), default=None,
                   help="MPI ranks, one slab of the domain each (re-launches under mpirun -n N)")
    p.add_argument("--oversubscribe", action="store_true", help="allow more --ranks than this machine's cores")
    p.add_argument("--split-axis", choices=("x", "y", "z"), default=None,
                   help="axis cut into slabs with --ranks (default: the longest)")
    p.add_argument("--ensemble", type=Count(1), default=None, metavar="N",
                   help="N independent realisations (seeds seed, seed+1, ...) advanced together in the same "
                        "launches (with --ranks: a batch of consecutive members per rank); writes "
                        "NAME.ensemble.h5 with the mean and standard error of the results")
    p.add_argument("--search", choices=("lists", "cells"), default="lists",  # kernels.passes.SEARCHES
                   help="neighbour search: Verlet lists (default), or cells, list-free (the same numbers bit for "
                        "bit, about a seventh of the memory; one device)")
    p.set_defaults(func=cmd_run)


def build_parser() -> argparse.ArgumentParser:
    """The command line: its subcommands, each option with its kind (warpsph.options)."""
    from warpsph.render import CAMERAS, COLOURS

    parser = Parser(prog="warpsph", description="stochastic SPH for multiphase flow, in Warp")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--verbose", action="store_true", help="also show Warp's line for every module it loads")
    sub = parser.add_subparsers(dest="command", required=True)
    add_run(sub, common)
    p = sub.add_parser("plan", parents=[common], help="the kernels of one step of a scenario, in order, with the "
                       "terms in each")
    p.add_argument("scenario", help="a scenario's name")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
    p.set_defaults(func=cmd_plan)
    p = sub.add_parser("render", parents=[common], help="render a run's frames to a movie or PNGs, off-screen")
    p.add_argument("run", type=InputFile(), help="the run's H5MD file")
    p.add_argument("--out", type=OutputFile(MOVIES, "of PNG frames"), default=None,
                   help="NAME.mp4, NAME.gif or a folder for PNG frames (default: RUN.mp4 beside the run)")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier rendering at --out")
    p.add_argument("--color", default="velocity", choices=COLOURS, help="the field that colours the fluid")
    p.add_argument("--size", type=Pixels(), default="1280x720", help="WIDTHxHEIGHT in pixels")
    p.add_argument("--fps", type=Count(1), default=10, help="frames per second of a movie")
    p.add_argument("--frames", type=Frames(), default=None, help="START:STOP, frame indices (default: all)")
    p.add_argument("--camera", default=None, choices=CAMERAS, help="default: xy in 2D, iso in 3D")
    p.set_defaults(func=cmd_render)
    p = sub.add_parser("info", parents=[common], help="what a run file holds and whether it is complete")
    p.add_argument("run", type=InputFile())
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("list", parents=[common], help="scenarios and their parameters")
    p.set_defaults(func=cmd_list)
    p = sub.add_parser("bench", parents=[common], help="time steps of a periodic box")
    p.add_argument("--device", type=Device(), default=None)
    p.add_argument("--dim", default="3", choices=("2", "3"))
    p.add_argument("--sizes", type=Counts(), default="1e4,1e5", help="comma-separated particle counts")
    p.add_argument("--steps", type=Count(1), default=20)
    p.add_argument("--variants", default="plain,reorder,reorder+graph",
                   help="comma-separated: plain, reorder, reorder+graph, noise+graph")
    p.add_argument("--poiseuille", action="store_true", help="also time the default 2D Poiseuille run")
    p.add_argument("--on-device", action="store_true",
                   help="make the boxes on the device, no particle on the host (the variants of the box)")
    p.add_argument("--render", action="store_true", help="time rendering 100 frames of 1e5 particles at 1280x720 instead")
    p.add_argument("--solids", type=Count(0), default=0, metavar="N",
                   help="time the cylinder array at N particles per diameter against a fluid box of as many instead")
    p.add_argument("--ensemble", choices=("thermal_box", "wall_drop"), default=None,
                   help="time a batched ensemble of --members runs against one system of as many particles instead")
    p.add_argument("--members", type=Count(1), default=256, help="with --ensemble: its members (default 256)")
    p.add_argument("--out", type=OutputFile((".json",)), default=None,
                   help="write the timings there (JSON, with their provenance)")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("validate", parents=[common], help="run a validation study and draw its chart")
    p.add_argument("study", help="channel-convergence, fdt-timestep, ... (warpsph.studies.all_studies)")
    p.add_argument("--out", type=Folder(), default="docs/figures", help="folder for the PNG (default: docs/figures)")
    p.add_argument("--device", type=Device(), default=None)
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="change a study parameter (a number, true/false, comma-separated numbers or text)")
    p.add_argument("--work", type=Folder(), default=None, metavar="DIR",
                   help="keep the study's runs in DIR/STUDY.DEVICE: a rerun reads the complete ones back and "
                        "continues the stopped ones from their checkpoints (default: temporary folders)")
    p.add_argument("--chart-only", action="store_true", help="redraw the chart from OUT/STUDY.<device>.json")
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("docs", parents=[common], help="make the tables of measured numbers in README.md and docs/ "
                       "from the stored results (docs/figures, bench/results)")
    p.add_argument("--check", action="store_true", help="only say which pages are out of date (exit 1 if any)")
    p.add_argument("--root", default=".", help="the repository (default: here)")
    p.set_defaults(func=cmd_docs)
    return parser


def main(argv=None) -> int:
    """The command's exit status: 0, 2 for bad input (one line on stderr, by rank 0 of an MPI
    run), 130 for Ctrl-C."""
    from warpsph.parallel.launch import finish, rank

    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # a bad command line (Parser.error) or --help
        return exc.code
    args.argv = argv
    start_warp(args.verbose)
    from warpsph.progress import Interrupted

    try:
        check_device(getattr(args, "device", None))
        return finish(args.func(args))
    except Interrupted as exc:
        print(stopped(exc), file=sys.stderr)
        return 130
    except KeyboardInterrupt:  # before a run's first step, or a second Ctrl-C
        print("warpsph: stopped by Ctrl-C; where a checkpoint was written, warpsph info RUN.h5.part says how to "
              "continue", file=sys.stderr)
        return 130
    except (ParameterError, ValueError, RuntimeError, OSError) as exc:
        if rank() == 0:
            print(f"warpsph: error: {exc}", file=sys.stderr)
        return finish(2)


if __name__ == "__main__":
    sys.exit(main())
