#!/usr/bin/env python3
"""Do the answers move with the numerical terms? Runs the default case
(cases/notched_beam, hybrid) and the stress pulse (cases/hybrid_pulse, in
the three modes) with each numerical coefficient at its default, halved and
doubled (or off), and tabulates the answers (final midspan deflection,
first spring break, failure mode) and the share of the input energy the
numerical terms take (summary.json numerical_work).

    python3 scripts/numerical_terms_study.py build/bin/hybeam [--out DIR]

The table it prints is the one in docs/theory_sph.md, "Numerical terms".
"""
import argparse
import json
import os
import subprocess

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("hybeam")
ap.add_argument("--out", default="numerical-terms-study")
a = ap.parse_args()
src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
beam = os.path.join(src, "cases", "notched_beam", "notched_beam.prm")
pulse = os.path.join(src, "cases", "hybrid_pulse", "pulse.prm")

variants = [("defaults", [])]
for entry, values in [("fem/linear bulk viscosity", ["0", "0.03", "0.12"]),
                      ("fem/quadratic bulk viscosity", ["0.6", "2.4"]),
                      ("sph/artificial viscosity/alpha", ["0.25", "1"]),
                      ("sph/artificial viscosity/beta", ["0.25", "1"]),
                      ("sph/hourglass control", ["0.05", "0.2"])]:
    for v in values:
        variants.append((f"{entry} = {v}", [f"{entry}={v}"]))


def run(case, name, sets):
    out = os.path.join(a.out, name)
    cmd = [a.hybeam, case, "--output", out, "--overwrite", "--quiet", "--set", "run/name=run"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None
    return json.load(open(os.path.join(out, "run", "summary.json")))


print("| variant | deflection mm | first break ms | failure | numerical / input, beam | pulse fem | pulse hybrid | pulse sph |")
print("|---|---|---|---|---|---|---|---|")
for k, (label, sets) in enumerate(variants):
    s = run(beam, f"beam{k}", sets + ["run/output interval=0.0002"])
    row = [label]
    if s is None:
        row += ["failed"] * 4
    else:
        fb = s["first_break_time"]
        row += [f"{-1000 * s['final_midspan_deflection']:.3f}" if s['final_midspan_deflection'] < 0 else f"{1000 * s['final_midspan_deflection']:.3f}",
                f"{1000 * fb:.4f}" if fb else "-", s["failure_mode"],
                f"{100 * s['numerical_work']['fraction_of_input']:.2f}%"]
    for mode in ("fem", "hybrid", "sph"):
        p = run(pulse, f"pulse{k}-{mode}", sets + [f"mode={mode}"])
        row.append("failed" if p is None else f"{100 * p['numerical_work']['fraction_of_input']:.2f}%")
    print("| " + " | ".join(row) + " |", flush=True)
