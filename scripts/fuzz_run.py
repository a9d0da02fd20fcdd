#!/usr/bin/env python3
"""Mutation fuzzing of `tread run`: the solver side of bad input (docs/fuzzing.md).

The cargo-fuzz target covers the front end (grammar to model). This script covers what it
cannot reach: numbers that read fine but make no physical sense (negative moduli, zero
increments, NaN-prone values, huge loads), deleted or doubled data lines and keyword
lines, changed keyword parameters, on whole decks that run. Each mutated deck is run with
`tread run`; a panic (exit status 101, "panicked" in the output), a signal, or an exit
status other than 0 (ran), 1 (diagnostic) or 2 (stopped with a diagnostic, results kept)
is a finding. A time-out is reported apart: usually a legitimately long run (mass scaling
removed, a load made huge), sometimes a hang worth a look.

  scripts/fuzz_run.py --corpus DIR [--corpus DIR ...] [--cases N] [--seed S]
                      [--mutations K] [--timeout SECONDS] [--tread PATH] [--keep DIR]

A corpus is a folder of decks (their includes beside them). The suite's own decks make a
good one: `TREAD_KEEP_DECKS=DIR cargo test --release --test end_to_end <modules>` writes
every deck that `run_text` runs into DIR.
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

VALUES = ["-1", "0", "0.", "-0.", "1e30", "-1e30", "nan", "inf", "1e-300", "abc", "",
          "99999999999", "2147483648", "-5", "1.5", "1e308", "3", "7", "1,2"]
PARAMETER_VALUES = ["0", "-1", "X", "1e30", ""]


def mutate(lines, rng):
    """One random mutation of `lines` in place; returns what it did."""
    data = [k for k, l in enumerate(lines) if l.strip() and not l.lstrip().startswith("*")]
    keywords = [k for k, l in enumerate(lines)
                if l.lstrip().startswith("*") and not l.lstrip().startswith("**")]
    kind = rng.choice(["field", "field", "field", "delete", "duplicate", "parameter",
                       "delete keyword"])
    if kind == "field" and data:
        k = rng.choice(data)
        fields = lines[k].split(",")
        j = rng.randrange(len(fields))
        value = rng.choice(VALUES)
        what = f"line {k + 1} field {j + 1}: {fields[j].strip()!r} -> {value!r}"
        fields[j] = value
        lines[k] = ",".join(fields)
        return what
    if kind == "delete" and data:
        k = rng.choice(data)
        what = f"line {k + 1} deleted: {lines[k][:60]!r}"
        del lines[k]
        return what
    if kind == "duplicate" and data:
        k = rng.choice(data)
        lines.insert(k, lines[k])
        return f"line {k + 1} doubled"
    if kind == "parameter" and keywords:
        k = rng.choice(keywords)
        values = re.findall(r"=\s*([^,]+)", lines[k])
        if values:
            old, new = rng.choice(values), rng.choice(PARAMETER_VALUES)
            lines[k] = lines[k].replace(old, new, 1)
            return f"line {k + 1} parameter {old.strip()!r} -> {new!r}"
    if kind == "delete keyword" and keywords:
        k = rng.choice(keywords)
        what = f"keyword line {k + 1} deleted: {lines[k][:60]!r}"
        del lines[k]
        return what
    return "unchanged"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--corpus", action="append", required=True, help="folder of decks")
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--mutations", type=int, default=3, help="at most K mutations per deck")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--tread", default="target/release/tread")
    ap.add_argument("--keep", default="fuzz-run-findings", help="where findings are copied")
    args = ap.parse_args()
    tread = os.path.abspath(args.tread)
    seeds = [(folder, name) for folder in args.corpus for name in sorted(os.listdir(folder))
             if name.lower().endswith(".inp")]
    if not seeds:
        sys.exit("no .inp decks in the corpus")
    rng = random.Random(args.seed)
    findings, timeouts = 0, 0
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    for case in range(args.cases):
        folder, name = rng.choice(seeds)
        with open(os.path.join(folder, name), errors="replace") as f:
            lines = f.read().split("\n")
        what = "; ".join(mutate(lines, rng) for _ in range(rng.randint(1, args.mutations)))
        with tempfile.TemporaryDirectory() as work:
            run_dir = os.path.join(work, "deck")
            shutil.copytree(folder, run_dir, ignore=shutil.ignore_patterns(
                "*.h5", "*.dat.ref", "REF", "out"))
            deck = os.path.join(run_dir, "mutated_" + name)
            with open(deck, "w") as f:
                f.write("\n".join(lines))
            try:
                p = subprocess.run([tread, "run", deck, "-o", os.path.join(work, "out")],
                                   capture_output=True, text=True, timeout=args.timeout, env=env)
                status, output = p.returncode, p.stdout + p.stderr
            except subprocess.TimeoutExpired:
                status, output = None, ""
            if status is None:
                timeouts += 1
                print(f"[{case}] time-out ({args.timeout:.0f} s) {name}: {what}", flush=True)
                continue
            if status in (0, 1, 2) and "panicked" not in output:
                continue
            findings += 1
            os.makedirs(args.keep, exist_ok=True)
            kept = os.path.join(args.keep, f"case{case}_{name}")
            shutil.copy(deck, kept)
            print(f"[{case}] FINDING status {status} {name}: {what}\n  kept as {kept}\n"
                  + "\n".join("  " + l for l in output.strip().split("\n")[-12:]), flush=True)
    print(f"{args.cases} cases from {len(seeds)} decks: {findings} findings, {timeouts} time-outs")
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
