"""Ensembles: N independent realisations of a scenario, seeds seed, seed + 1, ..., advanced as
one batch on a device (warpsph.run.run_batch), or over MPI ranks, each rank a batch of
consecutive members; rank 0 writes each result per realisation, its mean and standard error."""

import json
import os

import h5py
import numpy as np

from warpsph import __version__
from warpsph.io import atomic_path
from warpsph.parallel.launch import rank_device
from warpsph.params import ParameterError, resolve
from warpsph.run import run_batch


def ensemble(scenario, overrides=None, *, realisations: int, comm=None, out_dir="runs", device=None, quiet=False,
             log=print, search="lists", overwrite=True) -> dict | None:
    """``realisations`` independent runs of ``scenario`` with seeds seed + k (k = 0, 1, ...), each
    writing ``out_dir/realisation_k``: one batch on ``device``, or with an MPI ``comm`` a batch of
    consecutive members on each rank's device. Rank 0 writes ``out_dir/NAME.ensemble.h5``: every
    numeric result per realisation, its mean and standard error (sample standard deviation /
    sqrt(N)); it returns {name: (mean, stderr)}, the others None. ``search``: the neighbour search
    (warpsph.solver.Solver); ``overwrite`` False: an earlier ensemble's file in ``out_dir`` is an error."""
    rank, size = (0, 1) if comm is None else (comm.Get_rank(), comm.Get_size())
    if "seed" not in scenario.params:
        raise ParameterError(f"--ensemble: scenario {scenario.name!r} has no 'seed' parameter; its runs "
                             "would all be the same")
    if not (isinstance(realisations, int) and realisations >= size):
        raise ParameterError(f"--ensemble {realisations!r}: allowed: an integer >= the number of ranks ({size})")
    params = resolve(scenario.params, overrides)  # bad input stops every rank before any work
    path = os.path.join(out_dir, f"{scenario.name}.ensemble.h5")
    if os.path.exists(path) and not overwrite:
        raise ParameterError(f"--out {out_dir}: {path} holds an earlier ensemble's result; allowed: --overwrite to "
                             "replace it, another --out")
    if comm is not None:
        device = rank_device(comm, device)
    bounds = [realisations * r // size for r in range(size + 1)]  # rank r: members bounds[r] ... bounds[r+1] - 1
    mine = range(bounds[rank], bounds[rank + 1])
    runs = run_batch(scenario, overrides, [params["seed"] + k for k in mine], out_dir=out_dir, device=device,
                     first=mine.start, quiet=True, log=log if rank == 0 and not quiet else (lambda *_: None),
                     search=search, overwrite=overwrite)
    results = [{key: np.asarray(v, dtype=np.float64) for key, v in res.results.items() if np.asarray(v).dtype.kind in "biuf"}
               for res in runs]
    table = {}
    for key in sorted(results[0]):
        local = np.stack([r[key].ravel() for r in results])
        if comm is None:
            table[key] = local.reshape((realisations,) + results[0][key].shape)
            continue
        from mpi4py import MPI

        width = local.shape[1]
        counts = np.diff(bounds) * width
        out = np.empty((realisations, width)) if rank == 0 else None
        comm.Gatherv([np.ascontiguousarray(local), MPI.DOUBLE],
                     [out, counts, np.asarray(bounds[:-1]) * width, MPI.DOUBLE] if rank == 0 else None, root=0)
        if rank == 0:
            table[key] = out.reshape((realisations,) + results[0][key].shape)
    if rank != 0:
        return None
    summary = {key: (v.mean(axis=0), v.std(axis=0, ddof=1) / np.sqrt(realisations) if realisations > 1
                     else np.full(v.shape[1:], np.nan)) for key, v in table.items()}
    os.makedirs(out_dir, exist_ok=True)
    with h5py.File(atomic_path(path), "w") as f:
        f.attrs.update({"json": json.dumps(params, sort_keys=True), "version": __version__,
                        "scenario": scenario.name, "realisations": realisations, "ranks": size})
        f.create_dataset("seed", data=params["seed"] + np.arange(realisations))
        for key, v in table.items():
            f.create_dataset(f"realisations/{key}", data=v)
            f.create_dataset(f"mean/{key}", data=summary[key][0])
            f.create_dataset(f"stderr/{key}", data=summary[key][1])
    os.replace(atomic_path(path), path)
    log(f"wrote {path}")
    return summary
