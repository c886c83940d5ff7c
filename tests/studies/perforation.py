"""Perforation is an outcome, not a fault (docs/studies.md, "Fragments and
perforation"), on the small coarse notched beam of tests/studies:

1. At 90 m/s to 1.2 ms the striker punches a plug out of the beam. FEM-only
   with 8 elements through the thickness and SPH-only: the run completes
   (exit 0) with at least one fragment retired when it left the domain box;
   summary.json says perforation, gives the fragments' mass, velocity and
   energies and the striker's residual velocity. References: the plug moves
   ahead of the striker, so its velocity points down and its speed is at
   most about the striker's initial speed (within 10%: the plug is
   accelerated by the striker, never beyond it by more than the elastic
   rebound); its kinetic energy is at least (1/2) m |v|^2 of its mass and
   mean velocity (Cauchy-Schwarz) and, the plug moving nearly as one, at
   most 10% above it; the energy balance closes within
   1% with the fragment's energy booked as eroded (the run's own books),
   and the part that left with the fragments is reported apart as
   "ejected" in summary.json and history.csv (the same number to 1e-9).
2. ballistic-limit over [10, 90] m/s (tolerance 2 m/s), the range in which
   the limit is decided, completes with a bracket in SPH-only, FEM-only and
   hybrid modes: exit 0, width <= tol, the lower end holds and the upper end
   fails, and the 90 m/s run is a failure, not an error.
3. sweep over the striker velocity (20 and 90 m/s, SPH-only): both points
   complete; the 90 m/s point is a through crack with perforation, the
   20 m/s point holds.
"""
import csv
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402

CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
V = 90.0
START = time.time()
for mode, extra in (("fem", ["fem/elements through thickness=8"]), ("sph", [])):
    folder = t.run(CASE, f"mode={mode}", "run/end time=0.0012", f"striker/velocity={V}", *extra,
                   name=f"punch_{mode}")
    s = t.summary(folder)
    fr = s["fragments"]
    t.check(s["status"] == "completed" and fr["count"] >= 1,
            f"{mode}: completed with {fr['count']} fragment(s) retired")
    t.check(s["perforation"] is True, f"{mode}: summary.json says perforation")
    for f in fr["list"]:
        vx, vy = f["velocity"][0], f["velocity"][1]
        speed = (vx * vx + vy * vy) ** 0.5
        t.check(vy < 0 and speed <= 1.1 * V,
                f"{mode}: fragment at t = {f['time']*1e3:.3f} ms moves down at {speed:.1f} m/s "
                f"(<= 1.1 x {V:g})")
        ke = 0.5 * f["mass"] * speed * speed
        t.check(f["mass"] > 0 and ke * (1 - 1e-12) <= f["kinetic_energy"] <= 1.1 * ke,
                f"{mode}: fragment mass {f['mass']*1e3:.4f} g, kinetic energy "
                f"{f['kinetic_energy']:.4f} J against (1/2) m v^2 = {ke:.4f} J")
    # The energy that left with the fragments, apart (SPH: kinetic and
    # internal; FE: the cells' internal energy), in summary.json and in the
    # last history row.
    ej = sum(f["internal_energy"] + (f["kinetic_energy"] if mode == "sph" else 0.)
             for f in fr["list"])
    h = t.history(folder)
    t.check(abs(s["energy"]["ejected"] - ej) <= 1e-9 * ej and s["energy"]["ejected"] <=
            s["energy"]["eroded"] and abs(h["ejected"][-1] - ej) <= 1e-9 * ej and
            h["fragments"][-1] == fr["count"],
            f"{mode}: ejected energy {s['energy']['ejected']:.4f} J (summary, history) = the "
            f"fragments' {ej:.4f} J, part of the eroded {s['energy']['eroded']:.3f} J")
    t.check(abs(s["energy"]["balance_error"]) < 0.01,
            f"{mode}: energy balance error {s['energy']['balance_error']:.2e} < 1% "
            f"(eroded {s['energy']['eroded']:.3f} J)")
    t.check(s["striker_velocity"] < 0,
            f"{mode}: residual striker velocity (striker_velocity) {s['striker_velocity']:.2f} m/s")
t1 = time.time() - START

TOL = 2.0
for mode in ("sph", "fem", "hybrid"):
    out = os.path.join(t.SCRATCH, f"search_{mode}")
    subprocess.run(["rm", "-rf", out])
    p = subprocess.run([t.HYBEAM, "ballistic-limit", CASE, "--min", "10", "--max", str(int(V)),
                        "--tol", str(TOL), "--jobs", "2", "--output", out, "--set", f"mode={mode}",
                        "--set", "run/end time=0.0012"],
                       capture_output=True, text=True, timeout=1500)
    name = "small_notched_beam" + ("" if mode == "fem" else f"-{mode}") + "-ballistic-limit"
    res = json.load(open(os.path.join(out, name, "ballistic_limit.json"))) \
        if p.returncode == 0 else {}
    print(p.stdout[-600:], p.stderr[-1500:])
    lo, hi = res.get("v_low"), res.get("v_high")
    t.check(p.returncode == 0 and lo is not None and hi is not None and hi - lo <= TOL,
            f"{mode}: ballistic-limit over [10, 90] m/s exits {p.returncode} with the bracket "
            f"[{lo}, {hi}] m/s (width <= {TOL:g})")
    with open(os.path.join(out, name, "ballistic_limit.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    top = [r for r in rows if abs(float(r["velocity [m/s]"]) - V) < 1e-9]
    t.check(len(top) == 1 and top[0]["outcome"] == "fails",
            f"{mode}: the 90 m/s run is a failure outcome ({top[0]['outcome'] if top else 'missing'})")
t2 = time.time() - START - t1

out = os.path.join(t.SCRATCH, "sweep")
subprocess.run(["rm", "-rf", out])
p = subprocess.run([t.HYBEAM, "sweep", CASE, "--vary", "striker/velocity=20,90", "--jobs", "2",
                    "--output", out, "--set", "mode=sph", "--set", "run/end time=0.0012"],
                   capture_output=True, text=True, timeout=900)
print(p.stdout[-400:], p.stderr[-800:])
rows = []
if p.returncode == 0:
    with open(os.path.join(out, "small_notched_beam-sph-sweep", "sweep.csv"), newline="") as fh:
        rows = {float(r["striker/velocity"]): r for r in csv.DictReader(fh)}
t.check(p.returncode == 0 and len(rows) == 2 and all(r["run"] == "completed" for r in rows.values()),
        f"sweep over 20 and 90 m/s: exit {p.returncode}, both points completed")
t.check(rows and rows[90.0]["through_crack"] == "true" and rows[90.0]["perforation"] == "true" and
        rows[20.0]["through_crack"] == "false",
        "sweep: 90 m/s perforates with a through crack, 20 m/s holds")
print(f"timings: punches {t1:.1f} s, searches {t2:.1f} s, sweep {time.time() - START - t1 - t2:.1f} s")
t.finish()
