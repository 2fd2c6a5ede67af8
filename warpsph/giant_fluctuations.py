"""Nonequilibrium concentration fluctuations of a fluid held in a gradient (giant fluctuations; Vailati
et al. 2011, Ortiz de Zarate, Peluso and Sengers 2004): the linearised fluctuating equations, 2D.

A solution between walls at y = 0 and L, held at concentrations that make the gradient G = dc0/dy,
with gravity g along -y and the Boussinesq expansion beta. A horizontal mode q of the vertical
velocity w(y) and the concentration c(y) obeys

    (q^2 - d_y^2) dw/dt = -nu (q^2 - d_y^2)^2 w - q^2 g beta c + the random stress's curl
    dc/dt = D (d_y^2 - q^2) c - G w

The random stress heats the velocity to kB T; the advection of the gradient by it makes c's
nonequilibrium part. In the bulk (no walls) its structure factor is S(q) = S_inf / (q^4 + Lambda^4)
with S_inf = kB T G^2 / (rho D (nu + D)) and Lambda^4 = g beta |G| / (nu D) (docs/giant-fluctuations.md
derives both), normalised so that the mode c_q = A^-1 integral c exp(-i q x) dA of a box of area A has
<|c_q|^2> = S(q) / A.

Between walls (no slip, w = dw/dy = 0; concentration held, c = 0) ``confined_spectrum`` solves the
same equations on a grid across the gap: the stationary covariance of (w, c) from the Lyapunov
equation, the random stress's covariance the one that makes the Gibbs state at kB T stationary
(fluctuation-dissipation), and from it the gap-averaged c_bar_q = L^-1 integral c dy, whose
<|c_bar_q|^2> = S(q) / (L_x L) defines the confined S(q). At q L >> 1 it tends to the bulk's.
"""

import numpy as np
from scipy.linalg import solve_continuous_lyapunov


def s_inf(kT: float, gradient: float, rho: float, nu: float, diffusivity: float) -> float:
    """S_inf = kB T G^2 / (rho D (nu + D)) [1/m^2 in 2D]: kB T [J], G [1/m], rho [kg/m^2]."""
    return kT * gradient ** 2 / (rho * diffusivity * (nu + diffusivity))


def rolloff(g: float, beta: float, gradient: float, nu: float, diffusivity: float) -> float:
    """Lambda = (g beta |G| / (nu D))^(1/4) [1/m], where gravity damps the fluctuations (0 without it)."""
    return (g * beta * abs(gradient) / (nu * diffusivity)) ** 0.25


def bulk_spectrum(q, s_infinity: float, lam: float = 0.0):
    """S(q) = S_inf / (q^4 + Lambda^4) of an unbounded fluid in the gradient."""
    q = np.asarray(q, dtype=np.float64)
    return s_infinity / (q ** 4 + lam ** 4)


def confined_spectrum(q, *, width: float, kT: float, gradient: float, rho: float, nu: float, diffusivity: float,
                      g_beta: float = 0.0, cells: int = 96, slip: bool = False, correlation: bool = False):
    """S(q) of the gap-averaged concentration between walls held at fixed concentration, no-slip
    (w = dw/dy = 0) or with ``slip`` free-slip (w = d^2w/dy^2 = 0), from the linearised equations on
    ``cells`` cells across the gap (second-order differences, the walls' second condition by a
    mirror ghost: w_-1 = w_1 no-slip, -w_1 free-slip). ``g_beta`` = g beta [m/s^2], positive for a
    stable stratification (the denser fluid below, G beta < 0). With ``correlation``, also the time
    tau_2 = integral_0^inf rho(t)^2 dt [s] of c_bar_q's autocorrelation rho(t): a mean of |c_bar_q|^2
    (Gaussian) over a time T >> tau_2 has the relative standard error sqrt(2 tau_2 / T)."""
    h = width / cells
    n = cells - 1  # interior points; w and c vanish at the walls
    second = (np.diag(np.full(n - 1, 1.0), 1) + np.diag(np.full(n - 1, 1.0), -1) - 2 * np.eye(n)) / h ** 2
    fourth = second @ second  # free-slip: the ghost -w_1 leaves d_y^2 w = 0 at the wall
    if not slip:  # the ghost w_1 of dw/dy = 0: the clamped plate's 7 on the diagonal
        fourth[0, 0] += 2 / h ** 4
        fourth[-1, -1] += 2 / h ** 4
    weights = np.concatenate([np.zeros(n), np.full(n, h / width)])  # c_bar = L^-1 integral c dy
    spectrum, times = [], []
    for qk in np.atleast_1d(q):
        q2 = qk * qk
        a = q2 * np.eye(n) - second  # q^2 - d_y^2
        b = fourth - 2 * q2 * second + q2 * q2 * np.eye(n)  # (q^2 - d_y^2)^2, clamped
        a_inv = np.linalg.inv(a)
        # the kinetic energy of the mode is (rho / (2 q^2)) w.A w per unit length along x: mass
        # M = rho A / q^2, friction Gamma = rho nu B / q^2, and the random stress's covariance
        # 2 kB T Gamma / L_x (a grid point's weight h) for the Gibbs state; per unit L_x here
        drift = np.block([[-nu * a_inv @ b, -g_beta * q2 * a_inv],
                          [-gradient * np.eye(n), -diffusivity * a]])
        noise = np.zeros((2 * n, 2 * n))
        noise[:n, :n] = 2 * kT * (q2 / rho) * nu * a_inv @ b @ a_inv / h
        covariance = solve_continuous_lyapunov(drift, -noise)
        variance = weights @ covariance @ weights
        spectrum.append(width * variance)  # S = L_x L <|c_bar_q|^2>, per unit L_x
        if correlation:  # <c_bar(t) c_bar(0)> = u.exp(drift t) P u = sum_k g_k exp(lambda_k t)
            rates, vectors = np.linalg.eig(drift)
            g = (weights @ vectors) * np.linalg.solve(vectors, covariance @ weights) / variance
            times.append(float(np.real(-np.sum(np.outer(g, g) / (rates[:, None] + rates[None, :])))))
    return (np.array(spectrum), np.array(times)) if correlation else np.array(spectrum)


def log_slope(q, spectrum, error):
    """The weighted least-squares slope d ln S / d ln q over the points and its standard error
    (each point's ln S weighted by its relative error)."""
    x, y, w = np.log(q), np.log(spectrum), (np.asarray(spectrum) / np.asarray(error)) ** 2
    xm = np.sum(w * x) / np.sum(w)
    slope = np.sum(w * (x - xm) * (y - np.sum(w * y) / np.sum(w))) / np.sum(w * (x - xm) ** 2)
    return float(slope), float(1 / np.sqrt(np.sum(w * (x - xm) ** 2)))


def amplitude(spectrum, error, model):
    """The weighted least-squares factor A of S = A model and its standard error."""
    w = 1 / np.asarray(error) ** 2
    return float(np.sum(w * spectrum * model) / np.sum(w * model ** 2)), float(1 / np.sqrt(np.sum(w * model ** 2)))


def fit_rolloff(q, spectrum, error, confined, lam_guess: float, span: float = 2.0, points: int = 49):
    """The roll-off Lambda [1/m] and factor A of S = A confined(q, Lambda) that fit the spectrum
    best (least squares over a log grid of Lambda within ``span`` of ``lam_guess``, refined by a
    parabola), with Lambda's standard error from chi^2 rising by 1. ``confined(q, lam)`` is the
    theory's S(q) at roll-off lam."""
    grid = lam_guess * np.geomspace(1 / span, span, points)
    chi2 = []
    for lam in grid:
        model = confined(q, lam)
        a, _ = amplitude(spectrum, error, model)
        chi2.append(float(np.sum(((spectrum - a * model) / error) ** 2)))
    chi2 = np.array(chi2)
    k = int(np.clip(np.argmin(chi2), 1, points - 2))
    x = np.log(grid[k - 1:k + 2])
    c2, c1, c0 = np.polyfit(x, chi2[k - 1:k + 2], 2)
    best = float(np.exp(-c1 / (2 * c2))) if c2 > 0 else float(grid[k])
    a, _ = amplitude(spectrum, error, confined(q, best))
    return {"rolloff": best, "rolloff_error": best * float(1 / np.sqrt(c2)) if c2 > 0 else float("inf"),
            "amplitude": a, "chi2": float(np.min(chi2)), "at_edge": bool(np.argmin(chi2) in (0, points - 1))}
