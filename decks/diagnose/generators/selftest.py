"""Checks of the truth models against closed forms (numpy only; exits non-zero on failure).

    python3 decks/diagnose/generators/selftest.py

The effect-off paths are checked against tread itself (verify.py); these check the
effect-on paths, which tread cannot check because it does not have them yet (Prony,
Mullins) or has them only as FE elements (spring, dashpot).
"""

import math
import sys

import numpy as np

import truth

failures = []


def check(name, error, limit):
    ok = error <= limit
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {error:.2e} (limit {limit:.0e})")
    if not ok:
        failures.append(name)


# Dormand-Prince on y' = -y + sin t, y(0) = 1: y = 1.5 e^-t + (sin t - cos t) / 2.
t_out = np.linspace(0.5, 10.0, 20)
y = truth.rk45(lambda t, y: -y + math.sin(t), 0.0, [1.0], t_out, tol=1e-10)[:, 0]
exact = 1.5 * np.exp(-t_out) + (np.sin(t_out) - np.cos(t_out)) / 2
check("rk45 against the closed form of y' = -y + sin t", np.max(np.abs(y - exact)), 1e-8)

# Small-strain neo-Hooke: P = 6 C10 eps (E = 3 mu, mu = 2 C10).
eps = 1e-6
check("neo-Hooke small-strain modulus", abs(truth.nominal([0.5], 1 + eps) / eps - 3.0) / 3.0, 1e-5)

# Prony, small strain: ramp eps = r t for t <= t1, then hold. Linear viscoelasticity with
# the long-term modulus E_inf = 3: E(t) = E_inf (1 + g/(1-g) e^{-t/tau}), so
# sigma(t) = r int_0^min(t,t1) E(t - s) ds.
g, tau, r, t1 = 0.2, 2.0, 1e-7, 3.0
prog = truth.Piecewise([0.0, t1, 20.0], [0.0, r * t1, r * t1])
times = np.linspace(0.0, 20.0, 81)
p = truth.prony([0.5], [g], [tau], prog, times)


def sigma_exact(t):
    a, b = max(t - t1, 0.0), t  # integral over the age s' = t - s from a to b
    return 3.0 * r * ((b - a) + g / (1 - g) * tau * (math.exp(-a / tau) - math.exp(-b / tau)))


exact = np.array([sigma_exact(t) for t in times])
check("Prony ramp-hold against linear viscoelasticity (relative to peak)",
      np.max(np.abs(p - exact)) / np.max(exact), 1e-5)

# Mullins: on the primary path eta = 1; unloaded to U_dev = 0 after U_m,
# eta = 1 - erf(U_m / (m + beta U_m)) / r; the stress there is zero, so test just above it.
rr, m, beta = 3.0, 0.3, 0.1
prog = truth.Piecewise([0.0, 1.0, 2.0], [0.0, 1.0, 0.5])
times = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
pm = truth.mullins([0.5], rr, m, beta, prog, times)
primary = truth.nominal([0.5], 1.0 + prog.u(times))
check("Mullins: primary loading path is undamaged", np.max(np.abs(pm[:3] - primary[:3])), 1e-14)
um = truth.W_dev([0.5], truth.i1_uniaxial(2.0))
u = truth.W_dev([0.5], truth.i1_uniaxial(1.5))
eta = 1 - math.erf((um - u) / (m + beta * um)) / rr
check("Mullins: eta on unloading (Ogden-Roxburgh closed form)", abs(pm[4] / primary[4] - eta), 1e-14)

# Series spring: force-displacement splits into rubber and spring exactly.
prog = truth.Piecewise([0.0, 1.0], [0.0, 0.8])
times = np.linspace(0.0, 1.0, 11)
f = truth.series_spring([0.5], 10.0, prog, times)
lam = []
for fi in f:  # invert the rubber's P(lam) by bisection, independently of the Newton solve
    lo, hi = 0.2, 3.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if truth.nominal([0.5], mid) < fi else (lo, mid)
    lam.append(0.5 * (lo + hi))
u_back = np.array(lam) - 1.0 + f / 10.0
check("series spring: crosshead = rubber + spring", np.max(np.abs(u_back - prog.u(times))), 1e-12)

# Bergstrom-Boyce with S = 0: network A alone; with A = 0: network B never creeps, so the
# response is elastic with (1 + S) times the stress.
prog = truth.Sine(0.3, 0.5)
times = np.linspace(0.0, 2.0, 21)
elastic = truth.nominal([0.5], 1.0 + prog.u(times))
b0 = truth.bergstrom_boyce([0.5], 0.7, 0.0, 4.0, -1.0, 0.01, prog, times)
check("Bergstrom-Boyce without creep = (1 + S) x elastic", np.max(np.abs(b0 - 1.7 * elastic)), 1e-13)

# The full polynomial against its closed forms: Mooney-Rivlin 2 (lam - lam^-2)(C10 + C01/lam)
# and the Yeoh law of `nominal` (I1 terms only).
lam = np.linspace(0.55, 3.05, 26)  # not 1.0, where the stress is zero
mr = 2.0 * (lam - lam ** -2) * (0.4 + 0.1 / lam)
check("polynomial = Mooney-Rivlin closed form", np.max(np.abs(
    truth.polynomial_nominal({(1, 0): 0.4, (0, 1): 0.1}, lam) - mr)), 1e-14)
check("polynomial = Yeoh", np.max(np.abs(
    truth.polynomial_nominal({(1, 0): 0.5, (2, 0): -0.01, (3, 0): 0.004}, lam)
    - truth.nominal([0.5, -0.01, 0.004], lam))), 1e-14)
# Arruda-Boyce tends to neo-Hooke with C10 = mu/2 as lambda_m grows: the next term is
# of relative size 3 I1 / (5 lambda_m^2) (here < 2e-7 at lambda_m = 1e4).
check("Arruda-Boyce at lambda_m = 1e4 = neo-Hooke mu/2 (relative)", np.max(np.abs(
    truth.arruda_boyce_nominal(0.8, 1e4, lam) / truth.nominal([0.4], lam) - 1.0)), 2e-7)

sys.exit(1 if failures else 0)
