"""Bad options of the study commands stop before any run with exit code 2
and a message naming the option and the value (docs/studies.md)."""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402

CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
OUT = os.path.join(t.SCRATCH, "out")


def expect(code, substrings, *args):
    cmd = [t.HYBEAM] + list(args) + ["--output", OUT]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    text = p.stdout + p.stderr
    ok = p.returncode == code and all(s in text for s in substrings)
    t.check(ok, f"{' '.join(args)} -> exit {p.returncode} (expected {code}), message names "
                f"{substrings}" + ("" if ok else f"\n  got: {text.strip()[-600:]}"))


bl = ["ballistic-limit", CASE]
expect(2, ["--min = 50", "--max = 40"], *bl, "--min", "50", "--max", "40", "--tol", "1")
expect(2, ["--tol = 0", "> 0"], *bl, "--min", "5", "--max", "40", "--tol", "0")
expect(2, ["--tol = -1"], *bl, "--min", "5", "--max", "40", "--tol", "-1")
expect(2, ["--tol", "required"], *bl, "--min", "5", "--max", "40")
expect(2, ["--criterion 'cracked'", "through-crack, perforation"],
       *bl, "--min", "5", "--max", "40", "--tol", "1", "--criterion", "cracked")
expect(2, ["--min = -5"], *bl, "--min", "-5", "--max", "40", "--tol", "1")
expect(2, ["--min", "'fast'", "not a number"], *bl, "--min", "fast", "--max", "40", "--tol", "1")
expect(2, ["--jobs = '0'"], *bl, "--min", "5", "--max", "40", "--tol", "1", "--jobs", "0")
expect(2, ["--jobs = '1.5'"], *bl, "--min", "5", "--max", "40", "--tol", "1", "--jobs", "1.5")
expect(2, ["unknown option '--speed'"], *bl, "--speed", "5")
expect(2, ["striker/velocity", "50000"], *bl, "--min", "5", "--max", "50000", "--tol", "1")
expect(2, ["--set 'bogus/entry=1'"], *bl, "--min", "5", "--max", "40", "--tol", "1",
       "--set", "bogus/entry=1")
# --max-end-time: a time in seconds, at least the case's run/end time (0.4 ms).
expect(2, ["--max-end-time = '0'", "> 0"], *bl, "--min", "5", "--max", "40", "--tol", "1",
       "--max-end-time", "0")
expect(2, ["--max-end-time = '-1'"], *bl, "--min", "5", "--max", "40", "--tol", "1",
       "--max-end-time", "-1")
expect(2, ["--max-end-time = 0.0001 s", "run/end time = 0.0004 s"], *bl, "--min", "5", "--max",
       "40", "--tol", "1", "--max-end-time", "0.0001")
expect(2, ["checks/impact end kinetic fraction", "1.5"], *bl, "--min", "5", "--max", "40",
       "--tol", "1", "--set", "checks/impact end kinetic fraction=1.5")

sw = ["sweep", CASE]
expect(2, ["--max-end-time = '1e-3s'", "not a number"], *sw, "--vary", "notch/depth=0.001",
       "--max-end-time", "1e-3s")
expect(2, ["--max-end-time = 0.0002 s", "run/end time = 0.0004 s"], *sw, "--vary",
       "notch/depth=0.001", "--max-end-time", "0.0002")
expect(2, ["--vary 'notch/dpth'", "the closest are geometry/notch/depth"], *sw, "--vary",
       "notch/dpth=0.001,0.002")
expect(2, ["--vary 'width': 'width' is ambiguous", "geometry/notch/width", "striker/width"],
       *sw, "--vary", "width=0.001")
expect(2, ["sweep point depth=0", "geometry/notch/depth = 0"], *sw, "--vary", "notch/depth=0,0.002")
expect(2, ["--vary 'notch/depth=0.001,,0.002'", "empty value"], *sw, "--vary", "notch/depth=0.001,,0.002")
expect(2, ["--vary 'notch/depth'", "not of the form"], *sw, "--vary", "notch/depth")
expect(2, ["varied twice"], *sw, "--vary", "notch/depth=0.001", "--vary", "geometry/notch/depth=0.002")
expect(2, ["--vary 'striker/velocity'", "--ballistic-limit"],
       *sw, "--vary", "striker/velocity=10,20", "--ballistic-limit", "--min", "5", "--max", "40",
       "--tol", "1")
expect(2, ["--min", "add --ballistic-limit"], *sw, "--vary", "notch/depth=0.001", "--min", "5")
expect(2, ["--vary"], *sw)

cmp = ["compare", CASE]
expect(2, ["--modes: 'foo' is not a mode", "fem, sph, hybrid"], *cmp, "--modes", "fem,foo")
expect(2, ["--modes: 'fem' is given twice"], *cmp, "--modes", "fem,fem")
expect(2, ["--modes", "empty entry"], *cmp, "--modes", "fem,,sph")
expect(2, ["exactly one case file"], "compare", "--modes", "fem")
expect(2, ["cannot read the case file 'nothere.prm'"], "compare", "nothere.prm")

# Nothing ran: no run folders were made.
runs = []
for root, dirs, files in os.walk(OUT):
    runs += [os.path.join(root, f) for f in files if f == "summary.json"]
t.check(not runs, f"no run started for bad options (found {len(runs)} summary.json)")
t.finish()
