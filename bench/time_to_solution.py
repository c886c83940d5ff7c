#!/usr/bin/env python3
"""Time to solution of named cases, A/B: two hybeam binaries (a baseline and
the build under test) run each case in turn, in the same minutes, one run at
a time (wall times must not share the cores).

    python3 bench/time_to_solution.py OLD_HYBEAM NEW_HYBEAM [--suite default,long,ballistic]
                                      [--rounds N] [--out DIR] [--new-set KEY=VALUE ...]

Suites (names as in bench/README.md):
  default    cases/notched_beam in the three modes (hybrid, sph, fem)
  long       cases/long_beam at span/thickness 10, 25, 50, 100, three modes each
  ballistic  `hybeam ballistic-limit` on tests/studies/small_notched_beam.prm

For every case and binary it reports the wall time (the minimum over the
rounds; summary.json `wall_time` for a run, the process time for a study),
the steps, and the answers: final midspan deflection, failure mode, first
broken-spring time (or the critical-velocity bracket of a search), and the
ratios the targets in bench/README.md are set on. The baseline binary is a
build of the old revision in its own folder:
    git worktree add /tmp/old REV && (cd /tmp/old && scripts/build)
Where the new build has an entry the baseline lacks, --new-set gives the new
binary the value that reproduces the baseline's physics, e.g. --new-set
"geometry/notch/root radius=0" against a baseline with sharp notches only.
"""
import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import time

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("old")
ap.add_argument("new")
ap.add_argument("--suite", default="default,long,ballistic")
ap.add_argument("--rounds", type=int, default=1)
ap.add_argument("--out", default="bench-time-to-solution")
ap.add_argument("--ratios", default="10,25,50,100", help="span/thickness of the long suite")
ap.add_argument("--new-set", action="append", default=[], metavar="KEY=VALUE",
                help="an entry set for the new binary only (see above)")
a = ap.parse_args()
src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cases():
    """(name, kind, arguments) of every case of the chosen suites."""
    out = []
    suites = a.suite.split(",")
    if "default" in suites:
        for mode in ("hybrid", "sph", "fem"):
            out.append((f"default-{mode}", "run",
                        [os.path.join(src, "cases", "notched_beam", "notched_beam.prm"),
                         "--set", f"mode={mode}", "--set", "run/output interval=0.0002"]))
    if "long" in suites:
        H = 0.008
        for r in [int(x) for x in a.ratios.split(",")]:
            for mode in ("hybrid", "sph", "fem"):
                out.append((f"long-LH{r}-{mode}", "run",
                            [os.path.join(src, "cases", "long_beam", "long_beam.prm"),
                             "--set", f"mode={mode}", "--set", f"geometry/span={r * H}",
                             "--set", "run/output interval=0.0003"]))
    if "ballistic" in suites:
        out.append(("ballistic-limit", "study",
                    ["ballistic-limit", os.path.join(src, "tests", "studies", "small_notched_beam.prm"),
                     "--min", "10", "--max", "60", "--tol", "4", "--jobs", "1"]))
    return out


def run(binary, tag, name, kind, args):
    folder = os.path.join(a.out, tag, name)
    if os.path.isdir(folder):
        shutil.rmtree(folder)
    os.makedirs(folder)
    extra = [x for kv in a.new_set for x in ("--set", kv)] if tag == "new" else []
    if kind == "run":
        cmd = [binary] + args + extra + ["--output", folder, "--quiet", "--set", "run/name=run"]
    else:
        cmd = [binary] + args + extra + ["--output", folder]
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        print(p.stdout[-2000:], p.stderr[-2000:], file=sys.stderr)
        raise SystemExit(f"{tag} {name}: exit {p.returncode}: {' '.join(cmd)}")
    if kind == "run":
        s = json.load(open(os.path.join(folder, "run", "summary.json")))
        return dict(wall=s["wall_time"], steps=s["steps"], w=s["final_midspan_deflection"],
                    mode=s.get("failure_mode"), t_break=s.get("first_break_time"))
    res = None
    for root, _, files in os.walk(folder):
        if "ballistic_limit.json" in files:
            res = json.load(open(os.path.join(root, "ballistic_limit.json")))
    bracket = None
    if res:
        bracket = (res.get("v_low"), res.get("v_high"))
    return dict(wall=wall, steps=None, w=None, mode=None, t_break=None, bracket=bracket)


results = {}
todo = cases()
for rnd in range(a.rounds):
    for name, kind, args in todo:
        for tag, binary in (("old", a.old), ("new", a.new)):
            r = run(binary, tag, name, kind, args)
            key = (name, tag)
            if key not in results or r["wall"] < results[key]["wall"]:
                best = dict(r)
                best["all"] = results.get(key, {}).get("all", []) + [r["wall"]]
                results[key] = best
            else:
                results[key]["all"].append(r["wall"])
            print(f"{tag} {name}: {r['wall']:.2f} s, {r['steps']} steps", file=sys.stderr)


def rel(x, y):
    if x is None or y is None or y == 0:
        return "-"
    return f"{100 * (x - y) / abs(y):+.2f}%"


print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
      f"{a.rounds} round(s), old and new in turn; wall = minimum over the rounds\n")
print("| case | old s | new s | speed-up | old steps | new steps | w old mm | w new mm | Δw "
      "| failure old / new | first break old / new ms | Δ first break |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for name, kind, _ in todo:
    o, n = results[(name, "old")], results[(name, "new")]
    fmt = lambda v, k=1e3: "-" if v is None else f"{k * v:.4g}"
    if kind == "study":
        print(f"| {name} | {o['wall']:.1f} | {n['wall']:.1f} | {o['wall'] / n['wall']:.2f}× | - | - | - | - | - "
              f"| bracket {o['bracket']} / {n['bracket']} | - | - |")
        continue
    print(f"| {name} | {o['wall']:.2f} | {n['wall']:.2f} | {o['wall'] / n['wall']:.2f}× | {o['steps']} "
          f"| {n['steps']} | {fmt(o['w'])} | {fmt(n['w'])} | {rel(n['w'], o['w'])} | {o['mode']} / {n['mode']} "
          f"| {fmt(o['t_break'])} / {fmt(n['t_break'])} | {rel(n['t_break'], o['t_break'])} |")


def wall(name, tag):
    return results[(name, tag)]["wall"] if (name, tag) in results else None


print()
if wall("default-hybrid", "new"):
    print(f"- default hybrid: new {wall('default-hybrid', 'new'):.2f} s against old "
          f"{wall('default-hybrid', 'old'):.2f} s: {wall('default-hybrid', 'old') / wall('default-hybrid', 'new'):.2f}× "
          f"(target ≥ 4×); SPH-only (new) / hybrid (new) = "
          f"{wall('default-sph', 'new') / wall('default-hybrid', 'new'):.2f}× (target ≥ 3×)")
for r in [int(x) for x in a.ratios.split(",")] if "long" in a.suite else []:
    h, s, f = (wall(f"long-LH{r}-{m}", "new") for m in ("hybrid", "sph", "fem"))
    print(f"- L/H = {r} (new): SPH-only / hybrid = {s / h:.1f}×, hybrid / FEM-only = {h / f:.2f}×"
          + (" (targets at L/H = 100: ≥ 25×, ≤ 1.5×)" if r == 100 else ""))
