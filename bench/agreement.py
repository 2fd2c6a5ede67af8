"""Agreement of this tree with an earlier commit: the same runs, through the command line, compared
run by run (the engine issue's acceptance 1: deterministic results to 1e-6 relative).

    python -m bench.agreement --against 39c024c [--out bench/results] [--only poiseuille-20,...]

The earlier commit is checked out in a temporary ``git worktree`` and installed into a temporary
folder; every run goes through ``python -P -m warpsph.cli run`` of each tree on the CPU, so the
comparison needs only the command line and the H5MD file, which both versions share. For each run
the JSON holds the largest relative difference of every observable and of the final positions and
velocities (max |a - b| / max |a|, particles in the order of their initial positions, which two
versions may number differently), and whether they are bitwise equal; ``code`` records every
module of this tree's package (its runs go through other processes).
"""

import argparse
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from warpsph.provenance import code, package_files

# the Taylor-Green runs' vortex: 20 across, quintic kernel at h = dx, a perturbed lattice, to 0.2 T
TG_QUINTIC = {"n_side": 20, "kernel": "quintic", "h_over_dx": 1.0, "perturb": 0.05, "t_end": 0.2, "outputs": 4}
# name -> (scenario, --set overrides, extra command-line arguments)
RUNS = {
    **{f"poiseuille-{n}": ("poiseuille", {"n_across": n}, []) for n in (20, 40, 80)},
    **{f"couette-{n}": ("couette", {"n_across": n}, []) for n in (20, 40, 80)},
    "poiseuille-3d-10": ("poiseuille", {"dim": 3, "n_across": 10, "t_out": "0.225,1"}, []),
    "poiseuille-continuity-40": ("poiseuille", {"density": "continuity"}, []),
    "poiseuille-tait-wendland-20": ("poiseuille", {"eos": "tait", "kernel": "wendland_c2", "h_over_dx": 1.5,
                                                   "n_across": 20}, []),
    **{f"nonlocal-{case}-square-{n}": ("nonlocal_diffusion", {"case": case, "geometry": "square", "n_across": n}, [])
       for case in ("dirichlet", "neumann") for n in (10, 20, 40)},
    "nonlocal-flux-strip-20": ("nonlocal_diffusion", {"case": "flux"}, []),
    "box-3d": ("box", {"dim": 3, "n_side": 10, "v_rms": 1e-3, "nu": 1e-4, "t_out": "0.1"}, []),
    "thermal-box-2d": ("thermal_box", {"n_side": 16, "t_end": 5e-5, "frames": 10}, []),
    "thermal-box-3d": ("thermal_box", {"dim": 3, "n_side": 8, "t_end": 2e-5, "frames": 4}, []),
    "concentration-box": ("concentration_box", {"kT": 4.11e-21, "t_end": 1e-4, "frames": 10}, []),
    "slab-gaussian": ("slab", {"shape": "gaussian", "t_out": "2e-4"}, []),
    "slab-cosine": ("slab", {"shape": "cosine", "t_out": "2e-4"}, []),
    "drop-ratio-0.1": ("drop", {"shape": "gaussian", "n_x": 40, "n_y": 40, "density_ratio": 0.1, "nu": 1e-7,
                                "drop_radius": 8e-5, "t_out": "1e-4"}, []),
    "wall-drop-thermal": ("wall_drop", {"shape": "gaussian", "n_x": 48, "n_y": 24, "drop_radius": 8e-5,
                                        "kT": 1e-19, "nu": 1e-7, "theta0": 90.0, "seed": 0, "t_out": "2e-4"}, []),
    "taylor-green-shifting-delta-20": ("taylor_green", {**TG_QUINTIC, "density": "continuity", "method": "shifting",
                                                        "shifting": 1.5, "delta": 0.1}, []),
    "taylor-green-transport-20": ("taylor_green", {**TG_QUINTIC, "method": "transport", "transport": 1.0}, []),
    "cylinder-array-transport-10": ("cylinder_array", {"n_diameter": 10, "mach": 0.1, "t_end": 100, "frames": 10}, []),
    "poiseuille-2-ranks-x": ("poiseuille", {"n_across": 20, "t_out": "0.01,0.02"}, ["--ranks", "2", "--split-axis", "x"]),
    "thermal-box-2-ranks": ("thermal_box", {"n_side": 12, "t_end": 2e-5, "frames": 4}, ["--ranks", "2"]),
}


def install(commit: str, root: str) -> str:
    """Check ``commit`` out in a worktree and install it into a folder; the folder's path."""
    tree, site = os.path.join(root, "tree"), os.path.join(root, "site")
    subprocess.run(["git", "worktree", "add", "--detach", tree, commit], check=True, capture_output=True)
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--target",
                    site, tree], check=True, capture_output=True)
    return site


def run_cli(site: str | None, name: str, out: str) -> dict:
    """One run of ``RUNS[name]`` with the warpsph installed at ``site`` (None: this environment's)."""
    scenario, overrides, extra = RUNS[name]
    cmd = [sys.executable, "-P", "-m", "warpsph.cli", "run", scenario, "--device", "cpu", "--out", out, "--quiet",
           *[a for k, v in overrides.items() for a in ("--set", f"{k}={v}")], *extra]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMI"))}
    if site is not None:
        env["PYTHONPATH"] = site
    proc = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        return {"error": (proc.stdout + proc.stderr)[-2000:]}
    path = os.path.join(out, f"{scenario}.h5")
    values = {}
    with h5py.File(path) as f:
        if "particles" in f:
            g = f["particles/all"]
            # particles in the order of their initial positions: two versions may number them differently
            x0 = np.round(g["position/value"][0].astype(np.float64), 12)
            order = np.lexsort(x0.T[::-1])
            values["position"] = g["position/value"][-1].astype(np.float64)[order]
            values["velocity"] = g["velocity/value"][-1].astype(np.float64)[order]
            results = f["results"] if "results" in f else f["observables"]  # the name before and after v0.1
            for key in results:
                values[f"results/{key}"] = np.asarray(results[key][()], dtype=np.float64)
        else:  # nonlocal diffusion: the field and its error
            values["c"] = f["c"][:].astype(np.float64)
            values["l2_error"] = np.float64(f.attrs["l2_error"])
    return values


def compare(a: dict, b: dict) -> dict:
    """max |a - b| / max |a| and bitwise equality of every array the two runs share."""
    if "error" in a or "error" in b:
        return {"error": a.get("error") or b.get("error")}
    out = {}
    for key in sorted(set(a) & set(b)):
        x, y = np.atleast_1d(a[key]), np.atleast_1d(b[key])
        if x.shape != y.shape:
            out[key] = {"shape": [list(x.shape), list(y.shape)]}
            continue
        scale = np.max(np.abs(x)) if x.size else 0.0
        out[key] = {"max_relative": float(np.nanmax(np.abs(x - y)) / scale) if scale > 0 else 0.0,
                    "bitwise": bool(np.array_equal(x, y, equal_nan=True)), "value": float(x.ravel()[-1]) if x.size else None}
    return out


def commit_of(ref: str) -> str:
    return subprocess.run(["git", "rev-parse", "--short", ref], check=True, capture_output=True, text=True).stdout.strip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", required=True, help="the earlier commit")
    parser.add_argument("--out", default="bench/results")
    parser.add_argument("--only", default="", help="comma-separated run names (default: all)")
    args = parser.parse_args(argv)
    names = [n for n in args.only.split(",") if n] or list(RUNS)
    root = tempfile.mkdtemp(prefix="warpsph-agreement-")
    here, there = commit_of("HEAD"), commit_of(args.against)
    dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                                text=True).stdout.strip())
    table = {"this": here + ("+changes" if dirty else ""), "against": there,
             "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
             "device": f"cpu ({platform.processor() or platform.machine()})", "code": code(package_files()), "runs": {}}
    try:
        site = install(args.against, root)
        for name in names:
            new_dir, old_dir = os.path.join(root, "new", name), os.path.join(root, "old", name)
            os.makedirs(new_dir)
            os.makedirs(old_dir)
            result = compare(run_cli(site, name, old_dir), run_cli(None, name, new_dir))
            table["runs"][name] = {"scenario": RUNS[name][0], "set": RUNS[name][1], "args": RUNS[name][2], **result}
            worst = max((v.get("max_relative", 0.0) for v in result.values() if isinstance(v, dict)), default=0.0)
            print(f"{name}: " + (result["error"].splitlines()[-1] if "error" in result else
                                 f"largest relative difference {worst:.2e}"
                                 f"{' (bitwise equal)' if all(v.get('bitwise') for v in result.values()) else ''}"),
                  flush=True)
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", os.path.join(root, "tree")], capture_output=True)
        shutil.rmtree(root, ignore_errors=True)
    path = os.path.join(args.out, f"agreement_{table['this'].replace('+', '_')}_vs_{there}.json")
    os.makedirs(args.out, exist_ok=True)
    with open(path + ".part", "w") as f:
        json.dump(table, f, indent=1)
    os.replace(path + ".part", path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
