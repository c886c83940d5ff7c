"""hybeam compare (docs/studies.md, "Comparing modes"): writes report.md and the four plots,
and the report's numbers equal each run's summary.json (to the 6
significant digits the report prints: relative tolerance 5e-6, or 1e-12
absolute for zeros). Each mode's energy partition adds up to its input
energy within its balance error (tests/lib check_energy_partition),
so the check covers FEM-only and SPH-only runs as well as the hybrid.

Modes: fem always; sph and hybrid when this build runs them (probed with a
very short run). A mode this build cannot run is also compared, to check
that the report shows it as failed with its message.
"""
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402

CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
OUT = os.path.join(t.SCRATCH, "out")
ROOT = os.path.join(OUT, "small_notched_beam-compare")
SHORT = ["--set", "run/end time=0.0002", "--set", "run/output interval=0.0001",
         "--set", "striker/velocity=20"]


available = [m for m in ("sph", "hybrid") if t.mode_runs(CASE, m)]
unavailable = [m for m in ("sph", "hybrid") if m not in available]
modes = ["fem"] + available + unavailable[:1]
expect = 0 if not unavailable else 2
start = time.time()
p = subprocess.run([t.HYBEAM, "compare", CASE, "--modes", ",".join(modes), "--jobs", "2",
                    "--output", OUT] + SHORT, capture_output=True, text=True, timeout=2400)
dt = time.time() - start
print(p.stdout[-4000:], p.stderr[-2000:])
t.check(p.returncode == expect,
        f"compare --modes {','.join(modes)} exits {p.returncode} (expected {expect}: "
        f"{'all modes run' if not unavailable else unavailable[0] + ' cannot run in this build'}; "
        f"{dt:.1f} s)")

report = os.path.join(ROOT, "report.md")
t.check(os.path.exists(report), f"{report} written")
with open(report) as f:
    text = f.read()
print(text)
rows = {}
header = None
for line in text.splitlines():
    if line.startswith("| mode"):
        header = [c.strip() for c in line.strip("|").split("|")]
    elif line.startswith("| ") and header and not line.startswith("|---"):
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = dict(zip(header, cells))
t.check(sorted(rows) == sorted(modes), f"one table row per mode: {sorted(rows)}")

columns = {"wall time [s]": "wall_time", "steps": "steps",
           "final midspan deflection [m]": "final_midspan_deflection",
           "peak contact force [N]": "peak_contact_force",
           "max plastic strain [-]": "max_plastic_strain",
           "energy balance error [-]": ("energy", "balance_error")}
for mode in ["fem"] + available:
    s = t.summary(os.path.join(ROOT, mode))
    t.check_energy_partition(s, f"{mode}: ")
    row = rows.get(mode, {})
    t.check(row.get("status", "").startswith("completed"), f"{mode}: status {row.get('status')}")
    for col, key in columns.items():
        ref = s[key[0]][key[1]] if isinstance(key, tuple) else s[key]
        got = float(row.get(col, "nan"))
        ok = abs(got - ref) <= max(5e-6 * abs(ref), 1e-12)
        t.check(ok, f"{mode}: report {col} = {got:.6g} equals summary.json {ref:.10g}")
    want_mode = s.get("failure_mode")
    if want_mode is not None:
        t.check(row.get("failure mode") == want_mode,
                f"{mode}: failure mode {row.get('failure mode')!r} is the summary's {want_mode!r}")
    elif mode == "fem":
        t.check("(interim rule)" in row.get("failure mode", ""),
                f"{mode}: failure mode {row.get('failure mode')!r} is marked as from the interim rule")
    else:  # the interim rule judges FE erosion only
        t.check(row.get("failure mode", "").startswith("unknown"),
                f"{mode}: failure mode {row.get('failure mode')!r} is unknown without the keys")
for mode in unavailable[:1]:
    row = rows.get(mode, {})
    t.check(row.get("status", "").startswith("failed: exit 2") and "not available" in row["status"],
            f"{mode}: shown as failed with its message: {row.get('status')!r}")

for png in ("compare_deflection.png", "compare_striker_velocity.png", "compare_contact_force.png",
            "compare_energies.png"):
    f = os.path.join(ROOT, png)
    t.check(os.path.exists(f) and os.path.getsize(f) > 1000 and f"({png})" in text,
            f"plot {png} written and linked from the report")

# Without /usr/bin/python3 the tables are still written and the plots skipped.
env = dict(os.environ, HYBEAM_PYTHON="/nonexistent/python3")
q = subprocess.run([t.HYBEAM, "compare", CASE, "--modes", "fem", "--output",
                    os.path.join(t.SCRATCH, "noplot")] + SHORT,
                   capture_output=True, text=True, timeout=1200, env=env)
t.check(q.returncode == 0 and "plots skipped" in q.stdout and
        os.path.exists(os.path.join(t.SCRATCH, "noplot", "small_notched_beam-compare", "report.md")),
        f"without python the report is written and plots are skipped (exit {q.returncode})")
print(f"timing: compare {dt:.1f} s")
t.finish()
