"""Motion (issue 43): a wall whose surface slides along itself drives the fluid as a moving wall
does, and the fluid beside it is at kB T in its own frame; bad surface motions are refused."""

import pytest

from warpsph.domain import Domain
from warpsph.geometry import Ball, Body, Box, fill
from warpsph.params import ParameterError
from warpsph.run import run
from warpsph.scenarios import get_scenario


def test_a_wall_sliding_along_itself_drives_couette_flow(tmp_path):
    # the top wall's surface slides at U while its particles stay: the start-up series as the moving
    # wall gives it (at 40 across, largest relative L2 error 1.0e-3 either way, steady 5.9e-6 sliding
    # and 2.5e-6 moving)
    res = run(get_scenario("couette"), {"top_wall": "slides", "n_across": 20}, out_dir=str(tmp_path), device="cpu",
              quiet=True, log=lambda *_: None)
    assert res.checks and res.passed, res.checks


def test_the_fluid_beside_a_sliding_wall_is_at_kT_in_its_own_frame(tmp_path):
    # thermal_channel with the top wall's surface sliding at the thermal speed sqrt(kT / m), the
    # fluid in the steady shear U y / L: m <(v - U y / L)^2> / kT within 3% in each of the first
    # three layers at both walls and in the bulk (measured 0.988 ... 1.009). A wall whose surface
    # velocity the friction did not see drags the top layers to 1.87, 1.75, 1.71
    dx = 1e-3 / 20
    v_th = (4.11e-21 / (1e3 * dx ** 2)) ** 0.5
    res = run(get_scenario("thermal_channel"), {"wall_speed": v_th}, out_dir=str(tmp_path), device="cpu", quiet=True,
              log=lambda *_: None)
    top = res.results["top_temperature"]
    print(f"\nsliding at {v_th:.3g} m/s, the top wall's first three layers: {top.round(4).tolist()}")
    assert res.checks and res.passed, res.checks


@pytest.mark.parametrize("body, message", [
    (lambda: Body("b", Ball((0.0, 0.0, 0.0), 1e-3), velocity=(1e-3, 0.0, 0.0), spin=(0.0, 0.0, 1.0)),
     r"body 'b': a spinning body stays in place"),
    (lambda: Body("b", Ball((0.0, 0.0, 0.0), 1e-3), slide=(1.0, float("nan"), 0.0)),
     r"body 'b': its slide at t = 0 s is \[1.0, nan, 0.0\]; allowed: three finite numbers \[m/s\]"),
])
def test_bad_surface_motion_is_refused(body, message):
    with pytest.raises(ParameterError, match=message):
        body()


def test_a_body_that_is_not_of_revolution_cannot_spin_in_place():
    square = Body("square", Box((0.4e-3, 0.4e-3, -1.0), (0.6e-3, 0.6e-3, 1.0)), spin=(0.0, 0.0, 1.0),
                  centre=(0.5e-3, 0.5e-3, 0.0))
    domain = Domain(lo=(0.0, 0.0, 0.0), hi=(1e-3, 1e-3, 0.0), periodic=(True, True, False))
    with pytest.raises(ParameterError, match=r"body 'square': spinning at .* its surface would move across itself"):
        fill((square,), domain, 2.5e-5, 2, 7.5e-5)
