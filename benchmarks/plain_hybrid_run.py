"""The paper's Hybrid run (§IV-C) written by hand: V, F and μ of the navigation quadruple at the
paper preset, one solve_ivp per flow (DOP853, rtol 1e-8, atol 1e-10, terminal event μ − δ),
θ⁺ = θ̄ at a jump. The baseline of ``synverify simulate --preset paper --controller hybrid
--x0 X,Y --T T`` in benchmarks/bench_simulation.py. Run: ``python plain_hybrid_run.py X Y T``."""

import sys
from math import cos, log, sin, sqrt

import numpy as np
from scipy.integrate import solve_ivp

PO, R_O, R_S, RHO, GAMMA, K_P, K_THETA, THETA_BAR, DELTA = (0.0, 5.0), 2.0, 0.5, 15.0, 2.0264, 12.0, 0.02, 0.2, 0.0365


def parts(p1, p2, theta):
    """Rotated error e, the offset d = p − p_o, its norm r and the barrier β(r) with β'(r)."""
    d1, d2 = p1 - PO[0], p2 - PO[1]
    r = sqrt(d1 * d1 + d2 * d2)
    c, s = cos(theta), sin(theta)
    e1, e2 = PO[0] + d1 * c - d2 * s, PO[1] + d1 * s + d2 * c
    if r - R_O <= 0:  # inside the obstacle (a trial stage): undefined, as synverify's NaN
        beta = dbeta = float("nan")
    elif r - R_O <= R_S:
        beta, dbeta = (r - R_O - R_S) ** 2 * log(R_S / (r - R_O)), (
            2 * (r - R_O - R_S) * log(R_S / (r - R_O)) - (r - R_O - R_S) ** 2 / (r - R_O))
    else:
        beta = dbeta = 0.0
    return d1, d2, r, c, s, e1, e2, beta, dbeta


def V(z):
    *_, e1, e2, beta, _ = parts(*z)
    return GAMMA * z[2] ** 2 / 2 + RHO * beta + (e1 * e1 + e2 * e2) / 2


def F(t, z):
    d1, d2, r, c, s, e1, e2, _, dbeta = parts(*z)
    u1 = -K_P * (RHO * dbeta * d1 / r + e1 * c + e2 * s)
    u2 = -K_P * (RHO * dbeta * d2 / r - e1 * s + e2 * c)
    return np.array([u1, u2, -K_THETA * (GAMMA * z[2] + e1 * (-d1 * s - d2 * c) + e2 * (d1 * c - d2 * s))])


def mu_minus_delta(t, z):
    return V(z) - V((z[0], z[1], THETA_BAR)) - DELTA


mu_minus_delta.terminal, mu_minus_delta.direction = True, 1.0

if __name__ == "__main__":
    x, y, T = map(float, sys.argv[1:4])
    t, z, jumps = 0.0, np.array([x, y, 0.0]), []
    while t < T:
        if mu_minus_delta(t, z) >= 0:
            z, jumps = np.array([z[0], z[1], THETA_BAR]), jumps + [t]
            continue
        sol = solve_ivp(F, (t, T), z, method="DOP853", rtol=1e-8, atol=1e-10, events=mu_minus_delta)
        t, z = sol.t[-1], sol.y[:, -1]
    print(f"jumps at {jumps}, final state {z}")
