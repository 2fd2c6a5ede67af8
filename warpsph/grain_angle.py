"""The contact angle of a drop on a curved solid (a disc in 2D, a sphere in 3D): two circles
(spheres), the one fitted to the drop's a-b interface and the grain's own, meet at the angle
cos(theta) = (R_d^2 + R_c^2 - d^2) / (2 R_d R_c), d the distance of their centres, theta measured
inside fluid a (the flat wall's angle as R_c -> inf; issue 46's formula has the opposite sign, its
theta the angle in fluid b)."""

import math

import numpy as np

from warpsph.measure import fit_circle, interface_points


def fit_circle_geometric(points: np.ndarray, iterations: int = 50) -> tuple:
    """Circle (sphere) through points [m] minimising sum (|x - c| - R)^2 (Gauss-Newton from Kasa's
    algebraic fit, which is biased towards small radii on a short arc). Returns (centre, radius)."""
    centre, radius = fit_circle(points)
    for _ in range(iterations):
        offset = points - centre
        distance = np.linalg.norm(offset, axis=1)
        residual = distance - radius
        jacobian = np.column_stack([-offset / distance[:, None], -np.ones(len(points))])
        step, *_ = np.linalg.lstsq(jacobian, -residual, rcond=None)
        centre, radius = centre + step[:-1], radius + step[-1]
        if np.max(np.abs(step)) < 1e-9 * radius:
            break
    return centre, float(radius)


def grain_contact_angle(x: np.ndarray, phase: np.ndarray, a: int, b: int, dx: float, centre, radius: float,
                        exclude: float) -> float:
    """Static contact angle [degrees] inside phase a of a drop on a solid disc (sphere) of ``radius``
    R_c [m] about ``centre``: the geometric circle (sphere) of the a-b interface points farther than
    R_c + exclude from the grain's centre, against the grain's. The drop and the grain must lie
    inside the box, clear of its periodic seams."""
    x = x - np.asarray(centre, dtype=float)[:x.shape[1]]
    points = interface_points(x, phase, a, b, dx)
    points = points[np.linalg.norm(points, axis=1) > radius + exclude]
    if len(points) < 8:
        raise ValueError(f"only {len(points)} interface points off the grain's layer: the drop has spread or left")
    drop_centre, drop_radius = fit_circle_geometric(points)
    d2 = float(np.sum(np.square(drop_centre)))
    cosine = (drop_radius ** 2 + radius ** 2 - d2) / (2 * drop_radius * radius)
    return math.degrees(math.acos(np.clip(cosine, -1.0, 1.0)))
