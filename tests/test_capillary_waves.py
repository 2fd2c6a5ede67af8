"""The capillary-wave scene's height and modes, and its refusals (its physics: test_defaults runs the
default box, the GPU study capillary-waves the spectra)."""

import math

import numpy as np
import pytest

from warpsph.interface_modes import column_heights, height_modes, smoothing_transfer, wavevectors
from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario


def test_a_sinusoidal_interface_in_a_random_liquid_gives_its_modes_amplitude():
    """Particles at random (no lattice to lean on), fluid a below y = H/2 + a cos(q x): |h_q| = a / 2
    once divided by the smoothing's W(q) (0.73 at the fourth mode with s = 2 dx, so a missing or
    wrong correction fails), each mode within 4% over eight layouts."""
    rng = np.random.default_rng(7)
    dx, n, ny, a = 1e-5, 64, 40, 3e-5
    indices, q = wavevectors(n, 2, dx)
    for m in (1, 2, 4):
        measured = []
        for _ in range(8):
            x = rng.uniform(0, 1, (n * ny, 2)) * [n * dx, ny * dx]
            phase = np.where(x[:, 1] < ny * dx / 2 + a * np.cos(q[m - 1, 0] * x[:, 0]), 0, 1)
            heights = column_heights(x, phase, 0, 2, dx, n, 1, (ny * dx / 2 - 12 * dx, ny * dx / 2 + 12 * dx), 2 * dx)
            measured.append(abs(height_modes(heights, indices)[m - 1]) / (a / 2))
        transfer = smoothing_transfer(q[m - 1:m], 2 * dx, 2)[0]
        # the gaussian's transform, but for its cut-off at 3 s (up to 1.3% here)
        assert transfer == pytest.approx(math.exp(-(q[m - 1, 0] * 2 * dx) ** 2 / 2), rel=2e-2)
        assert np.mean(measured) / transfer == pytest.approx(1.0, abs=0.04)  # Poisson scatter 0.03 a layout


@pytest.mark.parametrize("overrides, words", [
    ({"G": -1.0}, "parameter 'G' = -1"),
    ({"G": 0.5}, "not allowed with density_ratio = 1"),
    ({"G": 0.5, "density_ratio": 2.0}, "takes the sign of 1 - density_ratio"),
    ({"kT": 0.0}, "the waves are thermal"),
    ({"kT": 1e-9}, "reaches the capillary speed"),
    ({"n_x": 28}, "q_min h_int < 1"),
    ({"n_y": 30}, "parameter 'n_y' = 30"),
])
def test_the_scene_refuses_what_it_cannot_measure(overrides, words):
    scene = get_scenario("capillary_waves")
    with pytest.raises(ParameterError, match=words):
        scene.setup(resolve(scene.params, overrides))
