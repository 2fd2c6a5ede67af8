"""The fluid next to walls stays at kB T: the wall friction has its fluctuation-dissipation partner.

The kinetic temperature m <v^2> / (d kB T) of each of the first three particle layers next to each
wall, and of the bulk, each the mean over the frames after equilibration with its block standard
error (warpsph.measure.block_mean), printed with the test. The bound is 3%; each test also asks
that the statistical errors be at most 1%, so that the bound is at least three of them. Without
the noise partner of the wall friction (warpsph 0.2.0) the first layer of the 2D channel sits at
0.47 kT. Navier walls (warpsph.terms.navier_slip) have a friction per direction, each with its noise.
"""

import math

import numpy as np
import pytest

from warpsph.run import run
from warpsph.scenarios import get_scenario

pytestmark = pytest.mark.slow  # each run 8 to 17 s of CPU time


def layers(results, walls) -> dict:
    """Layer name -> (T / kT, error), averaged over the components."""
    out = {}
    for wall in walls:
        for k, (t, e) in enumerate(zip(results[f"{wall}_temperature"], results[f"{wall}_error"])):
            out[f"{wall} layer {k + 1}"] = (np.mean(t), np.sqrt(np.sum(np.square(e))) / len(e))
    return out


def check(table: dict):
    print()
    for name, (t, e) in table.items():
        print(f"  {name:<22} T/kT = {t:.4f} +- {e:.4f}")
    for name, (t, e) in table.items():
        assert e < 0.01, f"{name}: statistical error {e:.4f}: too few samples for a 3% bound"
        assert abs(t - 1) < 0.03, f"{name}: T/kT = {t:.4f} +- {e:.4f}"


# the central viscous form damps a pair's relative velocity along the pair only: its velocities stay
# correlated longer, and its layers need 800 frames for a statistical error below 1%
@pytest.mark.parametrize("overrides", [{}, {"dim": 3, "n_across": 10, "n_along": 8, "frames": 400},
                                       {"slip_length": 1e-4}, {"slip_length": math.inf},
                                       {"viscous_form": "central", "frames": 800}],
                         ids=["2d", "3d", "2d-navier-slip-0.1H", "2d-free-slip", "2d-central"])
def test_channel_at_rest_stays_at_kT_next_to_both_walls(tmp_path, overrides):
    res = run(get_scenario("thermal_channel"), overrides, out_dir=str(tmp_path), device="cpu", quiet=True,
              log=lambda *_: None)
    r = res.results
    table = layers(r, ("bottom", "top"))
    table["bulk"] = (np.mean(r["bulk_temperature"]), np.sqrt(np.sum(np.square(r["bulk_error"]))) / r["bulk_error"].size)
    check(table)


def test_fluid_around_the_cylinders_stays_at_kT(tmp_path):
    over = {"force": 0.0, "kT": 4.11e-21, "transport": 0.0, "t_end": 1500.0, "frames": 600, "mach": 0.1}
    r = run(get_scenario("cylinder_array"), over, out_dir=str(tmp_path), device="cpu", quiet=True,
            log=lambda *_: None).results
    t, e = r["layer_temperature"], r["layer_error"]
    names = ["layer 1", "layer 2", "layer 3", "beyond"]
    check({n: (np.mean(t[k]), np.sqrt(np.sum(np.square(e[k]))) / e.shape[1]) for k, n in enumerate(names)})
