"""Slow (not run in CI): the notch sensitivity study of
cases/notch_sensitivity (the README's command): hybrid, dx = 1 mm, a
ballistic-limit search on the through crack for each of 12 notches (depth
1, 2, 3 mm x width 1, 2 mm x position midspan / quarter span), between 10
and 60 m/s to 5 m/s, runs of 2.5 ms. cases/notch_sensitivity/README.md
tabulates what it measured.

Checks (physics expectations, no published numbers exist for this beam):
- every search ends with a bracket no wider than the tolerance, or holds at
  --max (reported, exit code 2);
- depth: at each width and position the critical velocity does not rise as
  the notch gets deeper (a shorter ligament needs less work to cut), within
  the search tolerance (each estimate is known to +-tol/2);
- location: with the striker at midspan the notch at midspan (under the
  largest bending moment and membrane strain) needs no higher a velocity
  than the same notch at the quarter span (where the elastic clamped-beam
  moment under a central load is zero), within the tolerance.
A point that holds at --max counts as critical velocity > --max."""
import csv
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *  # noqa: E402,F401

CASE = case("notch_sensitivity/notch_sensitivity.prm")
OUT = os.path.join(SCRATCH, "out")
VMIN, VMAX, TOL = 10.0, 60.0, 5.0
cmd = [HYBEAM, "sweep", CASE,
       "--vary", "geometry/notch/depth=0.001,0.002,0.003",
       "--vary", "geometry/notch/width=0.001,0.002",
       "--vary", "geometry/notch/position=0,0.04",
       "--ballistic-limit", "--min", str(VMIN), "--max", str(VMAX), "--tol", str(TOL),
       "--set", "run/output interval=0.0005", "--jobs", "2", "--output", OUT]
print(" ".join(cmd))
start = time.time()
p = subprocess.run(cmd, capture_output=True, text=True, timeout=6 * 3600)
print(p.stdout[-4000:], p.stderr[-2000:])
print(f"sweep: exit {p.returncode}, {time.time() - start:.0f} s")
check(p.returncode in (0, 2), f"sweep exits 0 or 2 (a point holding at --max); got {p.returncode}")

with open(os.path.join(OUT, "notch_sensitivity-sweep", "sweep.csv"), newline="") as f:
    rows = list(csv.DictReader(f))
check(len(rows) == 12, f"12 points in sweep.csv (got {len(rows)})")
crit = {}
print("| depth [mm] | width [mm] | position [mm] | state | V_low [m/s] | V_high [m/s] | critical [m/s] |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    d, w, x = (float(r[f"geometry/notch/{k}"]) for k in ("depth", "width", "position"))
    lo = float(r["v_low [m/s]"] or "nan")
    hi = float(r["v_high [m/s]"] or "nan")
    if r["state"] == "converged":
        check(hi - lo <= TOL + 1e-9, f"d={d} w={w} x={x}: bracket [{lo:g}, {hi:g}] within {TOL:g}")
        v = float(r["critical_velocity [m/s]"])
    else:
        check(r["state"] == "no bracket: holds at --max", f"d={d} w={w} x={x}: state {r['state']}")
        v = math.inf
    crit[(d, w, x)] = v
    print(f"| {d*1e3:g} | {w*1e3:g} | {x*1e3:g} | {r['state']} | {lo:g} | {hi:g} | {v:g} |")

for w in (0.001, 0.002):
    for x in (0.0, 0.04):
        vs = [crit[(d, w, x)] for d in (0.001, 0.002, 0.003)]
        for a, b, da, db in zip(vs, vs[1:], (1, 2), (2, 3)):
            check(b <= a + TOL, f"w={w*1e3:g} mm, x={x*1e3:g} mm: critical velocity {b:g} m/s "
                                f"at depth {db} mm <= {a:g} + {TOL:g} at {da} mm")
    for d in (0.001, 0.002, 0.003):
        a, b = crit[(d, w, 0.0)], crit[(d, w, 0.04)]
        check(a <= b + TOL, f"d={d*1e3:g} mm, w={w*1e3:g} mm: midspan {a:g} m/s <= quarter span "
                            f"{b:g} + {TOL:g}")
finish()
