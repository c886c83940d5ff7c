"""hybeam ballistic-limit on a small coarse case (docs/studies.md, "Ballistic
limit"):

1. the search is interrupted (SIGTERM to the parent once two runs have
   completed); it exits 4 and keeps the completed runs;
2. the same command resumes: the completed velocities are not rerun (log
   line, and their summary.json files are untouched), and the search ends
   with a bracket V_high - V_low <= tol, where the run at V_low does not
   fail and the run at V_high does (both folders kept, outcomes read back
   from their summary.json here, independently of the command);
3. the tables (CSV, HDF5, JSON) hold every evaluated velocity; the plot is
   written;
4. runs that stop with a numerical fault are in the table as errors and the
   search stops with their exit code 3.

The outcome of a run: summary.json's "through_crack" when present, else the
interim rule on the eroded region (docs/studies.md), recomputed here.
"""
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402

CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
OUT = os.path.join(t.SCRATCH, "out")
FOLDER = os.path.join(OUT, "small_notched_beam-ballistic-limit")
V_MIN, V_MAX, TOL = 5.0, 65.0, 10.0
CMD = [t.HYBEAM, "ballistic-limit", CASE, "--min", str(V_MIN), "--max", str(V_MAX),
       "--tol", str(TOL), "--jobs", "2", "--output", OUT]


def through_crack(folder):
    """The criterion, read back from a run folder (key, else interim rule)."""
    s = t.summary(folder)
    if "through_crack" in s:
        return s["through_crack"]
    if s["eroded_cells"] == 0:
        return False
    # interim rule: H = 4 mm, 4 elements through the thickness, a 1 mm notch
    # at midspan (zone |x| < 4 mm): notch ligament 3 mm of three elements
    r = s["eroded_region"]
    xc = 0.5 * (r["x_min"] + r["x_max"])
    lig, h = (0.003, 0.001) if abs(xc) < 0.004 else (0.004, 0.001)
    return min(r["y_max"] - r["y_min"] + h, lig) >= 0.9 * lig - 1e-15


def completed_runs():
    out = {}
    if not os.path.isdir(FOLDER):
        return out
    for name in os.listdir(FOLDER):
        f = os.path.join(FOLDER, name, "summary.json")
        if name.startswith("v_") and os.path.exists(f):
            try:
                with open(f) as fh:
                    if json.load(fh).get("status") == "completed":
                        out[name] = os.stat(f).st_mtime_ns
            except ValueError:
                pass
    return out


# 1. Interrupt after two completed runs.
start = time.time()
p = subprocess.Popen(CMD, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
deadline = time.time() + 600
while time.time() < deadline and p.poll() is None and len(completed_runs()) < 2:
    time.sleep(0.2)
interrupted_early = p.poll() is not None
if not interrupted_early:
    p.send_signal(signal.SIGTERM)
first_out, _ = p.communicate(timeout=600)
t1 = time.time() - start
print(first_out)
t.check(not interrupted_early and p.returncode == 4,
        f"interrupted search exits 4 (got {p.returncode}; {t1:.1f} s)")
before = completed_runs()
t.check(len(before) >= 2, f"completed runs kept after the interruption: {sorted(before)}")

# Folders of runs cut before they finished, at velocities the resumed search
# may never come back to: one whose summary.json says "interrupted", one
# killed before it wrote any (both as hybeam leaves them). The resume must
# remove them, so that the folder holds only the runs in the table.
for name, status in (("v_7", "interrupted"), ("v_11", None)):
    os.makedirs(os.path.join(FOLDER, name), exist_ok=True)
    if status:
        with open(os.path.join(FOLDER, name, "summary.json"), "w") as fh:
            json.dump({"status": status}, fh)

# A completed run that did not fail and whose impact had not finished is
# continued by the resumed search (docs/studies.md, "finished impacts"),
# not kept as it is; which runs these are depends on where the SIGTERM fell.
def continued_on_resume(name):
    with open(os.path.join(FOLDER, name, "summary.json")) as fh:
        s = json.load(fh)
    return not s.get("through_crack") and not (s.get("impact") or {}).get("finished", True)


to_continue = {name for name in before if continued_on_resume(name)}

# 2. Resume.
start = time.time()
q = subprocess.run(CMD, capture_output=True, text=True, timeout=1800)
t2 = time.time() - start
print(q.stdout[-4000:], q.stderr[-2000:])
t.check(q.returncode == 0, f"resumed search exits 0 (got {q.returncode}; {t2:.1f} s)")
for name, mtime in sorted(before.items()):
    f = os.path.join(FOLDER, name, "summary.json")
    if name in to_continue:
        t.check(f"{name}: did not fail, but its impact has not finished" in q.stdout,
                f"{name}, completed before the interruption with its impact unfinished, is "
                "continued (log line)")
        continue
    t.check(f"{name}: completed earlier, not rerun" in q.stdout and
            os.stat(f).st_mtime_ns == mtime,
            f"{name} finished before the interruption is not rerun (log line, mtime unchanged)")
    t.check(f"v = {name[2:]} m/s: started" not in q.stdout and ": started" in q.stdout,
            f"{name} is not started again (no 'v = {name[2:]} m/s: started' line, others started)")

for name in ("v_7", "v_11"):
    t.check(f"{name}: interrupted earlier, no result; its folder is removed" in q.stdout and
            (not os.path.isdir(os.path.join(FOLDER, name)) or name in completed_runs()),
            f"{name}, a run cut before it finished, is removed on resume (log line)")

with open(os.path.join(FOLDER, "ballistic_limit.json")) as f:
    res = json.load(f)
print(json.dumps(res, indent=1))
t.check(res["state"] == "converged", f"state {res['state']!r} is 'converged'")
lo, hi = res["v_low"], res["v_high"]
t.check(hi - lo <= TOL + 1e-9 and V_MIN <= lo < hi <= V_MAX,
        f"bracket [{lo}, {hi}] m/s: width {hi - lo:g} <= tol {TOL:g}, inside [--min, --max]")
t.check(abs(res["critical_velocity"] - 0.5 * (lo + hi)) < 1e-9, "estimate is the midpoint")
for v, want, what in ((lo, False, "V_low holds"), (hi, True, "V_high fails")):
    folder = res["low_folder"] if want is False else res["high_folder"]
    ok = os.path.isdir(folder) and t.summary(folder)["status"] == "completed"
    t.check(ok, f"run folder of {what} is kept: {folder}")
    if ok:
        got = through_crack(folder)
        t.check(got == want, f"{what}: through_crack({v:g} m/s) = {got}")

# 3. Tables and plot.
with open(os.path.join(FOLDER, "ballistic_limit.csv"), newline="") as f:
    rows = list(csv.DictReader(f))
vs = sorted(float(r["velocity [m/s]"]) for r in rows)
dirs = sorted(float(n[2:]) for n in os.listdir(FOLDER) if n.startswith("v_"))
t.check(vs == dirs, f"CSV has every evaluated velocity: {vs}")
t.check(all(r["outcome"] in ("holds", "fails") for r in rows), "every run completed")
for r in rows:
    v = float(r["velocity [m/s]"])
    folder = r["folder"]
    want = through_crack(folder)
    t.check((r["outcome"] == "fails") == want,
            f"CSV outcome at {v:g} m/s ({r['outcome']}) matches its summary.json")
# k-section with 2 jobs: 2 ends + 2 per round; 60 m/s down to 10 needs 2 rounds
# (60/3^2 < 10): 6 runs uninterrupted. The SIGTERM may cut a round after one
# of its two points finished; the resumed search keeps that point and plans
# its rounds from the narrower bracket, which can cost one more run: at most 7.
t.check(6 <= len(rows) <= 7, f"2 ends + 2 rounds of 2 points (+1 from the round the interruption "
        f"cut) = 6 or 7 runs (got {len(rows)})")
try:
    import h5py
    with h5py.File(os.path.join(FOLDER, "ballistic_limit.h5"), "r") as h:
        hv = sorted(h["velocity"][:].tolist())
        unit = h["velocity"].attrs["unit"]
        unit = unit.decode() if isinstance(unit, bytes) else unit
        t.check(hv == vs and unit == "m/s" and abs(h.attrs["v_low"] - lo) < 1e-12 and
                abs(h.attrs["v_high"] - hi) < 1e-12,
                f"HDF5 table: velocities {hv} [{unit}], v_low/v_high attributes")
except ImportError:
    print("h5py missing: HDF5 table not checked")
png = os.path.join(FOLDER, "ballistic_limit.png")
t.check(os.path.exists(png) and os.path.getsize(png) > 1000, f"plot {png} written")
# 4. A run that does not complete is reported, not counted: a NaN injected
# at step 50 makes every run stop with exit 3 (numerical fault).
start = time.time()
bad_out = os.path.join(t.SCRATCH, "faults")
f = subprocess.run([t.HYBEAM, "ballistic-limit", CASE, "--min", "5", "--max", "65", "--tol", "10",
                    "--jobs", "2", "--output", bad_out, "--set", "checks/inject nan at step=50"],
                   capture_output=True, text=True, timeout=600)
t3 = time.time() - start
print(f.stdout[-2000:], f.stderr[-2000:])
with open(os.path.join(bad_out, "small_notched_beam-ballistic-limit", "ballistic_limit.csv"),
          newline="") as fh:
    bad_rows = list(csv.DictReader(fh))
t.check(f.returncode == 3 and "numerical fault" in f.stderr and "did not complete" in f.stderr,
        f"faulting runs: the search stops with exit 3 naming the run (got {f.returncode}; {t3:.1f} s)")
t.check(len(bad_rows) == 2 and all(r["outcome"] == "error" and r["run"].startswith("exit 3")
                                   for r in bad_rows),
        f"the table shows both ends as errors with exit 3: {[r['run'][:40] for r in bad_rows]}")
print(f"timings: interrupted part {t1:.1f} s, resumed part {t2:.1f} s, faults {t3:.1f} s")
t.finish()
