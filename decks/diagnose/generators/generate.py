"""Write every synthetic case folder of decks/diagnose/: base.inp, the *AMPLITUDE history
files it includes, the recordings (truth + Gaussian noise, deterministic seeds) and case.toml
(the test harness's arguments). READMEs are written by hand from verify.py's numbers.

    python3 decks/diagnose/generators/generate.py [CASE ...]
"""

import os
import sys

import numpy as np

import cases
import cube_deck
import truth

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def fmt(v):
    return repr(float(v)) if isinstance(v, (int, float, np.floating)) else str(v)


def recording_arg(rec):
    return ",".join([rec.file] + [f"{k}={fmt(v)}" for k, v in rec.overrides.items()])


DROP_NOTE = (
    "# heldout_drop: the drop of the raw held-out NRMSE (noise included) when the systematic\n"
    "# part of the base's residual is halved: with the effect at the noise level a drop by half\n"
    "# of the raw NRMSE is impossible (see README.md). noise_nrmse: the recordings' noise, sigma\n"
    "# over each recording's range, in the order of args.\n"
)


def write_case(case):
    folder = os.path.join(ROOT, case.name)
    os.makedirs(folder, exist_ok=True)
    text = cube_deck.deck(case.title, case.notes, case.parameters, case.material,
                          case.amplitude, case.step, case.magnitude)
    with open(os.path.join(folder, "base.inp"), "w") as f:
        f.write(text)
    noise_nrmse = []
    for k, rec in enumerate(case.recordings):
        if rec.history:
            name, amp = rec.history
            p = rec.program
            truth.write_amplitude(os.path.join(folder, name), amp, p.times, p.values,
                                  "displacement of the top face (mm) against time (s), "
                                  "written by generators/generate.py")
        t = rec.times()
        clean = case.truth(rec, t)
        noisy, sigma = truth.add_noise(clean, case.noise, case.seed + k)
        noise_nrmse.append(sigma / float(np.max(noisy) - np.min(noisy)))
        cols = [("RF3@TOP [N]", noisy)]
        if not getattr(case, "force_only", False):
            cols.append(("U3@TIP [mm]", rec.program.u(t)))
        truth.write_recording(
            os.path.join(folder, rec.file), t, cols,
            [f"diagnose case {case.name}: written by decks/diagnose/generators/generate.py",
             f"noise: Gaussian, sigma = {case.noise:g} x peak |RF3| = {sigma:.4g} N, seed {case.seed + k}"])
        print(f"{case.name}/{rec.file}: {len(t)} rows, peak {np.max(np.abs(clean)):.4g} N, noise sigma {sigma:.3g} N")
    args = []
    for rec in case.recordings:
        args += ["--recording", recording_arg(rec)]
    with open(os.path.join(folder, "case.toml"), "w") as f:
        f.write(f'description = "{case.title}"\n')
        f.write("args = [" + ", ".join('"' + a.replace('"', '\\"') + '"' for a in args) + "]\n")
        f.write("\n[expect]\n")
        f.write(f'verdict = "{case.verdict}"\n')
        if getattr(case, "law", None):
            f.write("# the form the candidate must keep (the lowest BIC of its forms)\n")
            f.write(f'law = "{case.law}"\n')
        if case.verdict != "none":
            f.write(DROP_NOTE)
        f.write(f"heldout_drop = {case.heldout_drop}\n")
        f.write("noise_nrmse = [" + ", ".join(f"{x:.4g}" for x in noise_nrmse) + "]\n")


if __name__ == "__main__":
    wanted = set(sys.argv[1:])
    for make in cases.ALL:
        c = make()
        if not wanted or c.name in wanted:
            write_case(c)
