"""Starting several MPI ranks: under mpirun, or re-launched by ``--ranks N``; each rank's device.

Re-launched ranks leave the command's exit status to rank 0, which writes it where ``relaunch``
reads it (STATUS_FILE), and exit 0: a refused run prints its one line once, without mpirun's
banner of a failed job.
"""

import os
import shutil
import subprocess
import sys
import tempfile

import warp as wp

from warpsph.params import ParameterError

MPI_ENV = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE")  # set by mpirun (OpenMPI, MPICH/Slurm, PMIx)
STATUS_FILE = "WARPSPH_STATUS_FILE"  # set by relaunch: the file where rank 0 leaves the exit status


def launched_ranks() -> int:
    """Number of ranks of the mpirun that started this process (0 when not under mpirun)."""
    for name in MPI_ENV:
        if name in os.environ:
            return int(os.environ[name])
    return 0


def mpirun_command(ranks: int) -> list:
    """``mpirun -n ranks`` with what OpenMPI needs in a container: --oversubscribe (more ranks
    than cores), ranks that yield the core while they wait (other processes share it),
    --allow-run-as-root when root, and the shared-memory transport without cross-memory attach
    (often forbidden in containers)."""
    launcher = shutil.which("mpirun") or shutil.which("mpiexec")
    if launcher is None:
        raise ParameterError(f"--ranks {ranks}: no mpirun or mpiexec on PATH; install MPI "
                             "(Debian: apt-get install openmpi-bin libopenmpi-dev) and mpi4py")
    cmd = [launcher, "-n", str(ranks)]
    if "Open MPI" in subprocess.run([launcher, "--version"], capture_output=True, text=True).stdout:
        cmd += ["--oversubscribe", "--mca", "mpi_yield_when_idle", "1", "--mca", "btl_vader_single_copy_mechanism", "none"]
        if os.geteuid() == 0:
            cmd.append("--allow-run-as-root")
    return cmd


def world():
    """MPI.COMM_WORLD (mpi4py imported here, so that one-rank runs do not need it)."""
    try:
        from mpi4py import MPI
    except ImportError:
        raise ParameterError("several ranks need mpi4py: pip install mpi4py (and an MPI library, e.g. "
                             "Debian's openmpi-bin libopenmpi-dev)") from None
    return MPI.COMM_WORLD


def rank() -> int:
    """This process's MPI rank (0 when not under mpirun)."""
    return world().Get_rank() if launched_ranks() else 0


def finish(status: int) -> int:
    """This process's exit status for the command's ``status``: under ``relaunch`` 0, rank 0
    leaving ``status`` in the status file; else ``status``."""
    path = os.environ.get(STATUS_FILE)
    if not (path and launched_ranks()):
        return status
    if rank() == 0:
        with open(path, "w") as f:
            f.write(str(status))
    return 0


def rank_device(comm, requested):
    """The device of this rank: ``cuda:<local rank>`` when CUDA is present (or ``requested`` is
    'cuda'), else the CPU; an explicit ``cpu`` or ``cuda:N`` is used as given."""
    from mpi4py import MPI

    if requested not in (None, "cuda"):
        return str(wp.get_device(requested))
    gpus = wp.get_cuda_device_count()
    if gpus == 0:
        if requested == "cuda":
            raise ParameterError("--device cuda: no CUDA device on this node")
        return "cpu"
    local = comm.Split_type(MPI.COMM_TYPE_SHARED).Get_rank()
    return f"cuda:{local % gpus}"


def relaunch(ranks: int, argv) -> int:
    """Run this command line again under ``mpirun -n ranks``; its exit status."""
    cmd = mpirun_command(ranks) + [sys.executable, "-P", "-m", "warpsph.cli"] + list(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "status")
        returned = subprocess.call(cmd, env={**os.environ, STATUS_FILE: path})
        if returned != 0 or not os.path.exists(path):  # a rank failed outside the command's own handling
            return returned
        with open(path) as f:
            return int(f.read())
