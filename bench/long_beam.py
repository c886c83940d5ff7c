#!/usr/bin/env python3
"""Long-beam study (time to solution against span): the same impact on clamped beams of
span/thickness = 10, 25, 50 and 100 (cases/long_beam with geometry/span
changed; the same SPH window and dx), run SPH-only, hybrid and FEM-only.
Prints a Markdown table of the run's wall time (summary.json: the time loop
and setup, without the ~1.3 s process start-up of loading the libraries,
which is the same for every run) and the process wall time, and the
midspan deflection at the end time, and the ratios the issue sets
targets on (hybrid >= 10x faster than SPH-only at L/H = 100 with the
deflection within 3%; hybrid <= 3x FEM-only).

    python3 bench/long_beam.py build/bin/hybeam [--ratios 10,25,50,100] [--out DIR]

Runs one case at a time (wall times must not share the cores)."""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

ap = argparse.ArgumentParser()
ap.add_argument("hybeam")
ap.add_argument("--ratios", default="10,25,50,100")
ap.add_argument("--out", default="bench-long-beam")
ap.add_argument("--end-time", default=None)
a = ap.parse_args()
src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
case = os.path.join(src, "cases", "long_beam", "long_beam.prm")
H = 0.008
rows = []
for r in [int(x) for x in a.ratios.split(",")]:
    res = {}
    for mode in ("sph", "hybrid", "fem"):
        name = f"LH{r}-{mode}"
        cmd = [a.hybeam, case, "--output", os.path.join(a.out, name), "--overwrite", "--quiet",
               "--set", f"mode={mode}", "--set", f"geometry/span={r * H}",
               "--set", "run/output interval=0.0003", "--set", "run/name=long_beam"]
        if a.end_time:
            cmd += ["--set", f"run/end time={a.end_time}"]
        t0 = time.time()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.time() - t0
        if p.returncode != 0:
            print(p.stderr, file=sys.stderr)
            raise SystemExit(f"{name}: exit {p.returncode}")
        s = json.load(open(os.path.join(a.out, name, "long_beam", "summary.json")))
        res[mode] = dict(wall=s["wall_time"], process=wall, steps=s["steps"],
                         w=s["final_midspan_deflection"],
                         particles=s["particles"], cells=s["fe_cells"])
        print(f"{name}: {s['wall_time']:.1f} s in the run, {wall:.1f} s with start-up, {s['steps']} steps, deflection {s['final_midspan_deflection']:.5g} m",
              file=sys.stderr)
    rows.append((r, res))

print(f"Machine: {platform.node()} {platform.processor() or platform.machine()}, "
      f"{os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}\n")
print("| L/H | SPH-only s | hybrid s | FEM-only s | process s (SPH / hybrid / FEM) | particles SPH / hybrid | FE cells hybrid / FEM "
      "| w SPH mm | w hybrid mm | w FEM mm | SPH/hybrid time | hybrid/FEM time | w hybrid vs SPH |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r, m in rows:
    s, h, f = m["sph"], m["hybrid"], m["fem"]
    print(f"| {r} | {s['wall']:.1f} | {h['wall']:.1f} | {f['wall']:.1f} | "
          f"{s['process']:.1f} / {h['process']:.1f} / {f['process']:.1f} | {s['particles']} / "
          f"{h['particles']} | {h['cells']} / {f['cells']} | {1e3 * s['w']:.3f} | {1e3 * h['w']:.3f} | "
          f"{1e3 * f['w']:.3f} | {s['wall'] / h['wall']:.1f}x | {h['wall'] / f['wall']:.2f}x | "
          f"{100 * (h['w'] / s['w'] - 1):+.2f}% |")
