"""The real-data cases of `tread diagnose`: measured files (copied with their provenance into
tests/data/) converted into recordings, the *AMPLITUDE histories that make the base decks
repeat the measured kinematics, and the base decks themselves.

    python3 decks/diagnose/generators/real_data.py

Nothing here is simulated: the recordings are the measured numbers, subsampled (every k-th
row, no smoothing) to keep diagnosis fast, in the decks' units (N, mm, s, MPa).
"""

import math
import os

import numpy as np

import cube_deck
import truth

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REPO = os.path.dirname(os.path.dirname(ROOT))
DATA = os.path.join(REPO, "tests", "data")


def load(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: a[:, i] for i, h in enumerate(header)}


def write_case_toml(folder, description, args, verdict, drop, extra=""):
    with open(os.path.join(folder, "case.toml"), "w") as f:
        f.write(f'description = "{description}"\n')
        f.write("args = [" + ", ".join('"' + a.replace('"', '\\"') + '"' for a in args) + "]\n")
        f.write(f'\n[expect]\nverdict = "{verdict}"\nheldout_drop = {drop}\n')
        f.write(extra)


def box_units(lx, ly, lz, what, d1_note):
    return "\n".join([
        "** Units: N, mm, s, tonne, MPa.",
        f"** One C3D8H element, an {lx:.7g} x {ly:.7g} x {lz:.7g} mm box: {what}.",
        "** The three symmetry planes keep the stress uniaxial and the lateral faces free; the",
        "** top face follows the measured displacement history (an *AMPLITUDE table included",
        "** from a file, magnitude 1 mm), so RF3@TOP is the specimen force the test measured.",
        f"** {d1_note}; written as a number, not fitted.",
    ])


# ------------------------------------------------------------------------ Treloar 1944


def treloar():
    src = load(os.path.join(DATA, "treloar1944", "treloar1944_uniaxial_tension.csv"))
    lam = src["stretch_lambda1"]
    p = src["nominal_stress_P11_MPa"]
    folder = os.path.join(ROOT, "real_treloar")
    os.makedirs(folder, exist_ok=True)
    # Quasi-static data without time: the "time" is a pseudo-time along the loading path,
    # equal to the nominal strain (1 s per unit strain), so the deck's history is u = t.
    t = lam - 1.0
    t_end = math.ceil(t[-1] * 10) / 10
    truth.write_recording(
        os.path.join(folder, "treloar_uniaxial.csv"),
        np.concatenate([[0.0], t]),
        [("RF3@TOP [N]", np.concatenate([[0.0], p])), ("U3@TIP [mm]", np.concatenate([[0.0], t]))],
        ["Treloar (1944) uniaxial tension of vulcanised natural rubber, from",
         "tests/data/treloar1944/treloar1944_uniaxial_tension.csv (see PROVENANCE.md there).",
         "time is a pseudo-time equal to the nominal strain lambda - 1 (the data have no time);",
         "RF3@TOP is the nominal stress (MPa) times the unit cube's 1 mm^2; the (0, 0) row is added."])
    truth.write_amplitude(os.path.join(folder, "history_ramp.inp"), "PULL", [0.0, t_end], [0.0, t_end],
                          "pseudo-time = nominal strain: u(t) = t mm on the unit cube")
    text = cube_deck.deck(
        "Diagnose case real_treloar: Treloar (1944) uniaxial tension against a neo-Hooke base",
        ["Quasi-static loading branch to lambda = 7.6; the time is a pseudo-time equal to the nominal",
         "strain (the data have no time), the top face moves u = t mm."],
        [("C10", "0.2", "material (fitted by diagnose): neo-Hooke C10 (MPa)"),
         ("hist", '"history_ramp.inp"', "loading (not fitted): u = t, *AMPLITUDE PULL"),
         ("dt", "0.01", "fixed increment (pseudo-s) and end of the ramp"),
         ("t_end", repr(float(t_end)), None)],
        ["*HYPERELASTIC, NEO HOOKE", "<C10>, 1e-3"],
        ["*INCLUDE, INPUT=<hist>"], ["*STATIC, DIRECT", "<dt>, <t_end>"], "1.0",
        units=cube_deck.UNITS.replace(
            "D1 = 1e-5 1/MPa (K/mu = 2e5) stands for the incompressible truth model:\n"
            "** its effect on the force is below 1e-5 of the peak.",
            "D1 = 1e-3 1/MPa (K/mu about 3500) stands for incompressible rubber: the\n"
            "** fitted C10 differs from the D1 = 0 fit by 0.2 %. (With D1 = 1e-5 the material-point\n"
            "** driver's Newton stalls at its 1e-12 tolerance near lambda = 6.3.)"))
    with open(os.path.join(folder, "base.inp"), "w") as f:
        f.write(text)
    write_case_toml(folder, "Treloar (1944) uniaxial tension, neo-Hooke base: strain stiffening left out",
                    ["--recording", "treloar_uniaxial.csv"], "hyperelastic-order", 0.5)
    print(f"real_treloar: {len(t) + 1} rows, t_end {t_end}")


# ------------------------------------------------------------------------ VHB 4910

VHB_L0, VHB_A0 = 80.0, 22.0
VHB_SIDE = math.sqrt(VHB_A0)
VHB_SRC = os.path.join(DATA, "real", "vhb4910_zhao2025")


def vhb():
    folder = os.path.join(ROOT, "real_vhb4910")
    os.makedirs(folder, exist_ok=True)
    args = []
    loops = [("0d01_3d0", 0.01, 50, 0.5), ("0d03_3d0", 0.03, 17, 1 / 6), ("0d05_3d0", 0.05, 10, 0.1)]
    for name, rate, every, dt in loops:
        src = load(os.path.join(VHB_SRC, "loading_unloading", name + ".csv"))
        t, u, force = src["time_s"], src["displacement_mm"], src["force_N"]
        keep = np.arange(0, len(t), every)
        if keep[-1] != len(t) - 1:
            keep = np.append(keep, len(t) - 1)
        t, u, force = t[keep], u[keep], force[keep]
        u = u - u[0]  # the history must start undeformed (the first sample is u = 0 already)
        hist = f"history_{name}.inp"
        truth.write_amplitude(os.path.join(folder, hist), "PULL", t, u,
                              f"VHB 4910 {name}: measured crosshead displacement (mm), every {every}th sample")
        rec = f"loop_{name}.csv"
        truth.write_recording(
            os.path.join(folder, rec), t, [("RF3@TOP [N]", force), ("U3@TIP [mm]", u)],
            [f"VHB 4910 load-unload at {rate} /s to lambda = 3 (Chongran-Zhao/VHB4910_data, a23efd8),",
             f"tests/data/real/vhb4910_zhao2025/loading_unloading/{name}.csv, every {every}th sample,",
             "measured force (N) and crosshead displacement (mm), not smoothed."])
        # The fixed increments must reach the last sample: the end is the next multiple of dt.
        t_end = round(math.ceil(t[-1] / dt - 1e-9) * dt, 9)
        args += ["--recording", f'{rec},hist="{hist}",dt={dt!r},t_end={t_end!r}']
        print(f"real_vhb4910/{rec}: {len(t)} rows, t_end {t_end}")
    heldout = []
    for name in ["2d0", "3d0"]:
        src = load(os.path.join(VHB_SRC, "relaxation", name + ".csv"))
        t, u, force = src["time_s"], src["displacement_mm"], src["force_N"]
        # The ramp (0.25 /s) and the first 20 s are sampled at 0.02-0.05 s; keep every 4th
        # sample there, then one per 5 s; stop at 600 s (the decimated file runs to 1800 s).
        t_peak = t[np.argmax(u)]
        fast = np.where(t <= t_peak + 20.0)[0][::4]
        slow = np.where((t > t_peak + 20.0) & (t <= 600.0))[0][::5]
        keep = np.concatenate([fast, slow])
        t, u, force = t[keep], u[keep] - u[0], force[keep]
        hist = f"history_relax_{name}.inp"
        truth.write_amplitude(os.path.join(folder, hist), "PULL", t, u,
                              f"VHB 4910 relaxation to lambda = {name.replace('d', '.')}: measured displacement (mm)")
        rec = f"relax_{name}.csv"
        truth.write_recording(
            os.path.join(folder, rec), t, [("RF3@TOP [N]", force), ("U3@TIP [mm]", u)],
            [f"VHB 4910 single-step relaxation, tests/data/real/vhb4910_zhao2025/relaxation/{name}.csv,",
             "held out: never given to tread diagnose; the test predicts it with diagnosed.inp."])
        heldout.append(f'{rec},hist="{hist}",dt=0.2,t_end={round(math.ceil(t[-1] / 0.2 - 1e-9) * 0.2, 9)!r}')
        print(f"real_vhb4910/{rec}: {len(t)} rows (held out)")
    text = cube_deck.deck(
        "Diagnose case real_vhb4910: VHB 4910 load-unload loops at three rates, purely hyperelastic base",
        ["Uniaxial load-unload to lambda = 3 at 0.01, 0.03, 0.05 /s (virgin specimens), measured",
         "displacement history; the base is Yeoh (three constants), no rate dependence."],
        [("C10", "0.008", "material (fitted by diagnose): Yeoh C10, C20, C30 (MPa)"),
         ("C20", "-1e-4", None),
         ("C30", "1e-5", None),
         ("hist", '"history_0d01_3d0.inp"', "loading (not fitted): the measured history, increment, end"),
         ("dt", "0.5", None),
         ("t_end", "400.5", None)],
        ["*HYPERELASTIC, YEOH", "<C10>, <C20>, <C30>, 0.01"],
        ["*INCLUDE, INPUT=<hist>"], ["*STATIC, DIRECT", "<dt>, <t_end>"], "1.0",
        nodes=cube_deck.box_nodes(VHB_SIDE, VHB_SIDE, VHB_L0),
        units=box_units(VHB_SIDE, VHB_SIDE, VHB_L0, "gauge length L0 = 80 mm and cross-section A0 = 22 mm^2 of the tests",
                        "D1 = 0.01 1/MPa (K = 200 MPa, K/mu about 1e4 for mu about 0.02 MPa) stands for incompressibility"))
    with open(os.path.join(folder, "base.inp"), "w") as f:
        f.write(text)
    extra = ("\n[heldout]\n# Relaxation records never given to tread diagnose: the harness runs base.inp and\n"
             "# diagnosed.inp on each (same overrides syntax) and compares the NRMSE of RF3@TOP.\n"
             "recordings = [" + ", ".join('"' + h.replace('"', '\\"') + '"' for h in heldout) + "]\n")
    write_case_toml(folder, "VHB 4910 loops at three rates, hyperelastic base: rate-dependent network left out",
                    args, "viscoelastic", 0.5,
                    "also_accepted = [\"hysteresis\"]   # either rate-dependent network is a right answer\n" + extra)


# ------------------------------------------------------------------------ HNBR 50

HNBR_L0, HNBR_A0 = 15.0, 170.410
HNBR_SIDE = math.sqrt(HNBR_A0)


def hnbr():
    folder = os.path.join(ROOT, "real_hnbr_relaxation")
    os.makedirs(folder, exist_ok=True)
    src = load(os.path.join(DATA, "real", "hnbr50_miehe_goktepe2005", "Fig9_relax.csv"))
    t, strain, force = src["time_s"], src["nominal_strain_ext_percent"], src["force_N"]
    # The tension staircase 0 -> 25 -> 50 -> 75 -> 100 -> 75 -> 50 -> 25 -> 0 % and its last
    # hold end at 28 842 s; the compression staircase after it is left out (a second test).
    last = t <= 28843.0
    t, strain, force = t[last], strain[last], force[last]
    u = strain / 100.0 * HNBR_L0
    truth.write_amplitude(os.path.join(folder, "history_staircase.inp"), "PULL", t, u,
                          "HNBR 50 multi-step relaxation: measured extensometer strain x L0 = 15 mm (mm)")
    # The deck's fixed increment is 20 s (1443 increments: diagnosis stays fast); a 5 s step
    # then falls inside one increment, so the samples of the first 60 s after each step start
    # are not recorded (the model cannot resolve them at this increment).
    moving = np.abs(np.gradient(strain, t)) > 1e-3
    starts = t[1:][np.diff(moving.astype(int)) == 1]
    starts = np.concatenate([[0.0], starts])
    near = np.zeros(len(t), bool)
    for s in starts:
        near |= (t >= s) & (t < s + 60.0)
    keep = ~near
    keep[0] = True
    truth.write_recording(
        os.path.join(folder, "staircase.csv"), t[keep],
        [("RF3@TOP [N]", force[keep]), ("U3@TIP [mm]", u[keep])],
        ["HNBR 50 multi-step relaxation (lab of S. Lee / J. Mendez, via saim074/msc-thesis-functions 8d0b334),",
         "tests/data/real/hnbr50_miehe_goktepe2005/Fig9_relax.csv up to 28 843 s (the tension staircase);",
         "measured force (N) and extensometer displacement (strain x 15 mm); samples within 60 s",
         "after each step start left out (the deck's increment is 20 s)."])
    text = cube_deck.deck(
        "Diagnose case real_hnbr_relaxation: HNBR 50 staircase with loading and unloading holds, Bergstrom-Boyce base",
        ["Strain staircase 0 -> 25 -> 50 -> 75 -> 100 -> 75 -> 50 -> 25 -> 0 %, holds of 3600 s, measured",
         "history; the base is neo-Hooke + *HYSTERESIS (Bergstrom-Boyce)."],
        [("C10", "0.2", "material (fitted by diagnose): C10 (MPa) and *HYSTERESIS S, A, m, C, E"),
         ("S", "1.0", None), ("m", "4.0", None), ("A", "0.5", None), ("C", "-1.0", None), ("E", "0.01", None),
         ("hist", '"history_staircase.inp"', "loading (not fitted): measured history, increment (s), end (s)"),
         ("dt", "20.0", None),
         ("t_end", "28860.0", None)],
        ["*HYPERELASTIC, NEO HOOKE", "<C10>, 1e-5", "*HYSTERESIS", "<S>, <A>, <m>, <C>, <E>"],
        ["*INCLUDE, INPUT=<hist>"], ["*STATIC, DIRECT", "<dt>, <t_end>"], "1.0",
        nodes=cube_deck.box_nodes(HNBR_SIDE, HNBR_SIDE, HNBR_L0),
        units=box_units(HNBR_SIDE, HNBR_SIDE, HNBR_L0, "gauge length 15 mm and cross-section 170.41 mm^2 of the test",
                        "D1 = 1e-5 1/MPa (K/mu about 5e5) stands for incompressibility"))
    with open(os.path.join(folder, "base.inp"), "w") as f:
        f.write(text)
    write_case_toml(folder, "HNBR 50 relaxation staircase, Bergstrom-Boyce base: equilibrium hysteresis no candidate has",
                    ["--recording", "staircase.csv"], "unexplained", 0)
    print(f"real_hnbr_relaxation/staircase.csv: {int(keep.sum())} rows of {len(t)}")


if __name__ == "__main__":
    treloar()
    vhb()
    hnbr()
