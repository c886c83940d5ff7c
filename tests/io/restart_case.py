"""--restart continues the same physics, and run/name is a plain name.

1. A finished run continued with a later end time (an allowed change):
   exit 0, the log names the change, used_parameters.prm of the folder
   stays the record of the case as it was started (what later restarts and
   the studies compare with), and the history ends at the new end time.
2. The same folder restarted with the density and the elements through the
   thickness changed: refused (exit 2), the message names both entries with
   their values in the checkpoint's run and now, and every file of the run
   folder keeps its bytes (compared with the folder before the attempt).
   The same values written differently (7850.0 for 7850) are no change.
3. run/name with a newline or another control character: refused with exit
   2 by the run and by hybeam check, the message names run/name and shows the
   character as \\x0a; no run folder is created."""
import hashlib
import os
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

case_file = case("fem_cantilever/cantilever.prm")
R = run(case_file, "run/end time=4e-5", "run/output interval=2e-5", name="r")


def restart(*sets):
    args = sum([["--set", s] for s in ("run/output interval=2e-5",) + sets], [])
    return subprocess.run([HYBEAM, case_file, "--restart", R, "--quiet"] + args,
                          capture_output=True, text=True, timeout=600)


def snapshot(folder):
    digest = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            digest[os.path.relpath(p, folder)] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return digest


# 1. a later end time
p = restart("run/end time=8e-5")
check(p.returncode == 0, f"restart with a later end time: exit {p.returncode} {p.stderr[-300:]}")
log = open(os.path.join(R, "log.txt")).read()
check("restart changes: run/end time = 8e-5 (the checkpoint's run: 4e-5)" in log,
      "the log names the change of run/end time")
used = open(os.path.join(R, "used_parameters.prm")).read().replace(" ", "")
check("setendtime=4e-5" in used and "setdensity=7850" in used,
      "used_parameters.prm stays the record of the case as started (end time 4e-5)")
rows = open(os.path.join(R, "history.csv")).read().splitlines()
t_last = float(rows[-1].split(",")[0])
check(abs(t_last - 8e-5) < 1e-12, f"the history ends at the new end time ({t_last:g} s)")

# 2. physics changed
before = snapshot(R)
p = restart("run/end time=1.2e-4", "material/density=7800", "fem/elements through thickness=2")
check(p.returncode == 2, f"restart with changed physics: exit {p.returncode} (expected 2)")
for text in ("material/density = 7800 (the checkpoint's run: 7850)",
             "fem/elements through thickness = 2 (the checkpoint's run: 4)"):
    check(text in p.stderr, f"the message names '{text}'")
check(snapshot(R) == before, "every file of the run folder keeps its bytes")

p = restart("run/end time=1.2e-4", "material/density=7850.0")
check(p.returncode == 0, f"density 7850.0 for 7850 is no change: exit {p.returncode} "
      f"{p.stderr.strip()[-200:]}")

# 3. control characters in run/name
for name, shown in (("bad\nname", "bad\\x0aname"), ("tab\there", "tab\\x09here")):
    out = os.path.join(SCRATCH, "names")
    p = subprocess.run([HYBEAM, case_file, "--output", out, "--quiet", "--set", f"run/name={name}",
                        "--set", "run/end time=2e-5"], capture_output=True, text=True, timeout=600)
    check(p.returncode == 2 and "run/name" in p.stderr and shown in p.stderr,
          f"run/name {shown!r}: exit {p.returncode}: {p.stderr.strip()[-200:]}")
    check(not os.path.exists(out) or os.listdir(out) == [], "no run folder is created")
    q = subprocess.run([HYBEAM, "check", case_file, "--set", f"run/name={name}"],
                       capture_output=True, text=True, timeout=600)
    check(q.returncode == 2 and shown in q.stderr, f"hybeam check refuses it too (exit {q.returncode})")
finish()
