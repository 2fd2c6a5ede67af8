"""Shared fixtures: every test that takes ``device`` runs on each available Warp device; a CUDA
device's runs are marked ``cuda`` (``-m "not cuda"`` leaves them out). The lanes (markers
``slow``, ``mpi``, ``cuda``) are registered in pyproject.toml."""

import pytest
import warp as wp

wp.config.quiet = True
wp.config.log_level = wp.LOG_WARNING  # no line per compiled module
wp.init()
DEVICES = ["cpu"] + [str(d) for d in wp.get_cuda_devices()]


@pytest.fixture(params=[pytest.param(d, marks=pytest.mark.cuda if d.startswith("cuda") else ()) for d in DEVICES])
def device(request):
    return request.param


def pytest_collection_modifyitems(config, items):
    """The slow lane's tests first, each file's in its order, then the rest: under ``-n`` with
    worksteal (pyproject.toml) the worker that runs out takes half of the other's queue, so the
    long runs are shared out while short tests are left to even out the end."""
    items[:] = sorted(items, key=lambda item: item.get_closest_marker("slow") is None)
