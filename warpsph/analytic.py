"""Analytic references the validations compare against (see ../shared/REFERENCES.md)."""

import numpy as np


def poiseuille_startup(y, t, *, force: float, nu: float, width: float, terms: int = 400):
    """Start-up plane Poiseuille flow between walls at y = 0 and y = width (Morris et al. 1997).

    v_x = F/(2 nu) y (L - y) - sum_n 4 F L^2/(nu pi^3 (2n+1)^3) sin((2n+1) pi y/L)
    exp(-(2n+1)^2 pi^2 nu t/L^2) [m/s]; force F [m/s^2], nu [m^2/s].
    """
    y = np.asarray(y, dtype=np.float64)
    L = width
    v = force / (2 * nu) * y * (L - y)
    for n in range(terms):
        k = 2 * n + 1
        v -= 4 * force * L**2 / (nu * np.pi**3 * k**3) * np.sin(k * np.pi * y / L) * np.exp(-k**2 * np.pi**2 * nu * t / L**2)
    return v


def couette_startup(y, t, *, wall_speed: float, nu: float, width: float, terms: int = 400):
    """Start-up plane Couette flow, top wall (y = width) at wall_speed from t = 0 (Morris et al. 1997).

    v_x = v0 y/L + sum_{n>=1} 2 v0/(n pi) (-1)^n sin(n pi y/L) exp(-nu n^2 pi^2 t/L^2) [m/s].
    """
    y = np.asarray(y, dtype=np.float64)
    L = width
    v = wall_speed * y / L
    for n in range(1, terms + 1):
        v += 2 * wall_speed / (n * np.pi) * (-1) ** n * np.sin(n * np.pi * y / L) * np.exp(-nu * n**2 * np.pi**2 * t / L**2)
    return v


def relative_l2(measured, exact) -> float:
    """||measured - exact||_2 / ||exact||_2."""
    exact = np.asarray(exact, dtype=np.float64)
    return float(np.linalg.norm(np.asarray(measured, dtype=np.float64) - exact) / np.linalg.norm(exact))
