"""Fits of a damped oscillation y ~ c + exp(-gamma t) (u cos omega t + w sin omega t): internal waves,
drop oscillations."""

import math

import numpy as np


def fit_damped_oscillation(t, y) -> dict:
    """y ~ c + exp(-gamma t) (u cos omega t + w sin omega t) by Gauss-Newton least squares on evenly
    spaced samples, started from the peak of y's periodogram (omega; zero-padded 16 times, so that a
    faster oscillation of smaller amplitude on top, an acoustic one, does not lead) and gamma = 0:
    omega [rad/s], gamma [1/s], their standard errors from the fit's covariance, and the amplitude
    (u^2 + w^2)^(1/2)."""
    t, y = np.asarray(t, dtype=np.float64), np.asarray(y, dtype=np.float64)
    d = y - y.mean()
    if np.count_nonzero(np.signbit(d[1:]) != np.signbit(d[:-1])) < 3:
        raise ValueError("fit_damped_oscillation: fewer than three crossings of the mean; sample a longer run")
    spacing = (t[-1] - t[0]) / (len(t) - 1)
    power = np.abs(np.fft.rfft(d, 16 * len(t)))
    omega = 2 * math.pi * np.fft.rfftfreq(16 * len(t), spacing)[1 + np.argmax(power[1:])]
    gamma = 0.0

    def parts(omega, gamma):
        e = np.exp(-gamma * t)
        return e * np.cos(omega * t), e * np.sin(omega * t)

    u, w, c = np.linalg.lstsq(np.stack([*parts(omega, gamma), np.ones_like(t)], 1), y, rcond=None)[0]
    x = np.array([u, w, c, omega, gamma])
    for _ in range(50):
        cs, sn = parts(x[3], x[4])
        model = x[0] * cs + x[1] * sn + x[2]
        jac = np.stack([cs, sn, np.ones_like(t), t * (x[1] * cs - x[0] * sn), -t * (x[0] * cs + x[1] * sn)], 1)
        step = np.linalg.lstsq(jac, y - model, rcond=None)[0]
        x = x + step
        if np.all(np.abs(step[3:]) <= 1e-10 * (np.abs(x[3:]) + 1.0)):
            break
    cs, sn = parts(x[3], x[4])
    residual = y - (x[0] * cs + x[1] * sn + x[2])
    covariance = np.linalg.inv(jac.T @ jac) * np.sum(residual ** 2) / max(len(t) - 5, 1)
    return {"omega": float(x[3]), "gamma": float(x[4]), "omega_error": float(math.sqrt(covariance[3, 3])),
            "gamma_error": float(math.sqrt(covariance[4, 4])), "amplitude": float(math.hypot(x[0], x[1]))}


