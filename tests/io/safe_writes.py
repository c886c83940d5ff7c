"""Writes stay in the run folder and --overwrite removes only HyBeam's files.

1. Symbolic links planted in the run folder at the temporary names an
   earlier HyBeam used (NAME.tmp) and at NAME.tmp.* names, pointing at a
   file outside: the run completes, the outside file keeps its bytes and
   every result is a regular file (temporary files are created with
   O_CREAT | O_EXCL | O_NOFOLLOW under fresh names and renamed into place).
2. steps/ planted as a link to an outside folder (with --overwrite): refused (exit 2, the
   message names steps and the link), nothing is written in the outside
   folder, and the run folder is left as it was found (only the link).
3. --overwrite of a finished run whose steps/ and checkpoint/ also hold
   files of the user: the user's files stay, HyBeam's files of the first run
   that the second does not write are gone (and a temporary file a killed
   run left beside one of them), and steps/ holds exactly the files the new
   solution.pvd names plus the user's.
4. A case refused during setup (a probe outside the body): exit 2 and the
   run folder is left as it was found (absent before: absent after; an empty
   folder stays empty), so the corrected run needs no --overwrite.
The references are the files as the test wrote them before each run."""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

case_file = case("fem_cantilever/cantilever.prm")
short = ["--set", "run/end time=4e-5", "--set", "run/output interval=1e-5"]


def hybeam(out, *extra):
    return subprocess.run([HYBEAM, case_file, "--output", out, "--quiet"] + short + list(extra),
                          capture_output=True, text=True, timeout=600)


outside = os.path.join(SCRATCH, "outside")
os.makedirs(outside)
victim = os.path.join(outside, "victim.txt")
open(victim, "w").write("precious\n")

# 1. links at temporary names
out1 = os.path.join(SCRATCH, "links")
R1 = os.path.join(out1, "cantilever")
os.makedirs(R1)
names = ["solution.pvd", "summary.json", "used_parameters.prm", "original.prm", "history.h5",
         "history.csv", "log.txt"]
for n in names:
    os.symlink(victim, os.path.join(R1, n + ".tmp"))
    os.symlink(victim, os.path.join(R1, f"{n}.tmp.{os.getpid()}.0"))
p = hybeam(out1)
check(p.returncode == 0, f"links at temporary names: the run completes (exit {p.returncode}) "
      f"{p.stderr.strip()[-300:]}")
check(open(victim).read() == "precious\n", "the file outside the run folder keeps its bytes")
for n in names:
    f = os.path.join(R1, n)
    check(os.path.isfile(f) and not os.path.islink(f), f"{n} is a regular file, not a link")

# 2. steps/ is a link out of the run folder
out2 = os.path.join(SCRATCH, "steps-link")
R2 = os.path.join(out2, "cantilever")
os.makedirs(R2)
target = os.path.join(outside, "steps")
os.makedirs(target)
os.symlink(target, os.path.join(R2, "steps"))
p = hybeam(out2, "--overwrite")
check(p.returncode == 2 and "steps" in p.stderr and "symbolic link" in p.stderr,
      f"steps/ as a link: exit {p.returncode} (expected 2): {p.stderr.strip()[-300:]}")
check(os.listdir(target) == [], "nothing written into the folder the link points at")
check(sorted(os.listdir(R2)) == ["steps"],
      f"the run folder is left as found (holds {sorted(os.listdir(R2))})")

# 3. --overwrite keeps the user's files
out3 = os.path.join(SCRATCH, "overwrite")
R3 = os.path.join(out3, "cantilever")
p = hybeam(out3)
check(p.returncode == 0, f"first run (exit {p.returncode})")
first_steps = set(os.listdir(os.path.join(R3, "steps")))
user = [os.path.join(R3, "notes.txt"), os.path.join(R3, "steps", "my-view.pvsm"),
        os.path.join(R3, "checkpoint", "keep.bin")]
user.append(os.path.join(R3, "notes.txt.tmp.1.2"))  # not beside a file of HyBeam's
for f in user:
    open(f, "w").write("user data\n")
stale = os.path.join(R3, "solution.pvd.tmp.999999.7")  # what a killed run leaves
open(stale, "w").write("half")
p = hybeam(out3, "--overwrite", "--set", "run/output interval=2e-5")
check(p.returncode == 0, f"--overwrite run (exit {p.returncode}) {p.stderr.strip()[-300:]}")
for f in user:
    check(os.path.exists(f) and open(f).read() == "user data\n",
          f"--overwrite keeps the user's {os.path.relpath(f, R3)}")
check(not os.path.exists(stale), "--overwrite removes a temporary file a killed run left")
listed = set()
for d in ET.parse(os.path.join(R3, "solution.pvd")).getroot().iter("DataSet"):
    stem = os.path.basename(d.get("file"))
    listed.add(stem)
    listed.add(stem[:-len(".vtm")])
now = set(os.listdir(os.path.join(R3, "steps")))
check(now == listed | {"my-view.pvsm"},
      f"steps/ holds the new run's {len(listed) // 2} outputs and the user's file "
      f"(first run: {len(first_steps) // 2} outputs; now {sorted(now)})")

# 4. refused during setup: the folder is left as found
out4 = os.path.join(SCRATCH, "refused")
R4 = os.path.join(out4, "cantilever")
p = hybeam(out4, "--set", "output/probes=5, 5")
check(p.returncode == 2 and "output/probes" in p.stderr,
      f"a probe outside the body is refused: exit {p.returncode}: {p.stderr.strip()[-200:]}")
check(not os.path.exists(R4), "the run folder it created is gone again")
os.makedirs(R4)
p = hybeam(out4, "--set", "output/probes=5, 5")
check(p.returncode == 2 and os.listdir(R4) == [],
      f"an empty run folder stays empty ({os.listdir(R4)})")
p = hybeam(out4)
check(p.returncode == 0, f"the corrected run needs no --overwrite (exit {p.returncode}) "
      f"{p.stderr.strip()[-200:]}")
finish()
