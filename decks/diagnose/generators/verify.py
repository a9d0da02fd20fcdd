"""The base-deck check of every synthetic case: the truth generator with the concealed effect
switched off and without noise, against `tread run base.inp` at the truth's constants
(`--set`), at every increment of every recording's test. Also prints how big the effect is
(RMS of truth - truth without the effect, over the recorded samples) against the noise.

For bases with *HYSTERESIS, tread's backward-Euler update is first order in the increment
(docs/theory/hysteresis.md), so the deck is also run at dt/2 and dt/4 and the Richardson
extrapolation 2 f(dt/4) - f(dt/2) is compared: that is the number that says whether deck and
generator model the same test; the difference at the deck's own dt is the discretisation
error the diagnosis sees.

    python3 decks/diagnose/generators/verify.py [CASE ...]   (TREAD=path/to/tread)
"""

import os
import subprocess
import sys
import tempfile

import numpy as np

import cases
import truth

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TREAD = os.environ.get("TREAD", os.path.join(ROOT, "..", "..", "target", "release", "tread"))


def run(deck, sets, scratch):
    cmd = [TREAD, "run", deck, "-o", scratch]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    subprocess.run(cmd, check=True, capture_output=True)
    job = os.path.splitext(os.path.basename(deck))[0]
    out = subprocess.run([TREAD, "post", "csv", os.path.join(scratch, job + ".h5"),
                          "--history", "RF3@TOP", "U3@TIP"],
                         check=True, capture_output=True, text=True).stdout
    a = np.loadtxt(out.splitlines()[1:], delimiter=",", ndmin=2)
    return a[:, 0], a[:, 1], a[:, 2]


def point(deck, sets, program, times, scratch):
    """P11 from `tread point` (the driver tread calibrate and tread diagnose use for this
    deck) along the test's nominal strain at the deck's increments."""
    table = os.path.join(scratch, "history.csv")
    with open(table, "w") as f:
        f.write("time,strain\n")
        for t in times:
            f.write(f"{float(t)!r},{float(program.u(t))!r}\n")
    out = os.path.join(scratch, "point.csv")
    cmd = [TREAD, "point", deck, "--material", "RUBBER", "--table", table, "-o", out]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    subprocess.run(cmd, check=True, capture_output=True)
    with open(out) as f:
        header = f.readline().strip().split(",")
    a = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    return a[:, header.index("P11")]


def linear_refit_residual(case, rec, clean):
    """RMS residual of the base law refitted (least squares, no noise) to the clean truth,
    for bases linear in their constants (neo-Hooke, Yeoh); None otherwise."""
    basis = getattr(case, "linear_basis", None)
    if basis is None:
        return None
    lam = 1.0 + rec.program.u(rec.times())
    cols = np.array([b(lam) for b in basis]).T
    coef, *_ = np.linalg.lstsq(cols, clean, rcond=None)
    return truth.rms(cols @ coef - clean), coef


def check(case):
    deck = os.path.join(ROOT, case.name, "base.inp")
    for rec in case.recordings:
        sets = dict(case.truth_set)
        sets.update(rec.overrides)
        with tempfile.TemporaryDirectory() as scratch:
            t, f, u = run(deck, sets, scratch)
            ref = case.base_truth(rec, t)
            peak = np.max(np.abs(ref))
            p = point(deck, sets, rec.program, t, scratch)
            line = (f"{case.name:20s} {rec.file:22s} {len(t):5d} incr  "
                    f"max|tread point - generator|/peak = {np.max(np.abs(p - ref)) / peak:.2e}"
                    f"  (tread run {np.max(np.abs(f - ref)) / peak:.2e})"
                    f"  U3 {np.max(np.abs(u - rec.program.u(t))):.1e} mm")
            if getattr(case, "bb_base", False):
                fine = {}
                for div in (2, 4):
                    s = dict(sets)
                    s["dt"] = rec.dt / div
                    tt, ff, _ = run(deck, s, scratch)
                    fine[div] = np.interp(t, tt, ff)
                rich = 2 * fine[4] - fine[2]
                line += (f"  dt/2 {np.max(np.abs(fine[2] - ref)) / peak:.2e}"
                         f"  dt/4 {np.max(np.abs(fine[4] - ref)) / peak:.2e}"
                         f"  Richardson {np.max(np.abs(rich - ref)) / peak:.2e}")
        ts = rec.times()
        clean = case.truth(rec, ts)
        eff = clean - case.base_truth(rec, ts)
        peak_rec = np.max(np.abs(clean))
        refit = linear_refit_residual(case, rec, clean)
        if refit is not None:
            line += (f"\n{'':20s} base refitted to the clean truth: residual RMS "
                     f"{refit[0] / peak_rec:.2%} of peak, constants {np.round(refit[1], 5)}")
        line += (f"\n{'':20s} effect RMS {truth.rms(eff) / peak_rec:.2%} of peak, "
                 f"max {np.max(np.abs(eff)) / peak_rec:.2%}; noise {case.noise:.2%} of peak")
        print(line, flush=True)


if __name__ == "__main__":
    wanted = set(sys.argv[1:])
    for make in cases.ALL:
        c = make()
        if not wanted or c.name in wanted:
            check(c)
