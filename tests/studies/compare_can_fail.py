"""hybeam compare runs every mode so that it can fail (docs/studies.md,
"Comparing modes"), on a copy of the small coarse notched beam of
tests/studies whose case file sets fem/erosion = false (as
cases/notched_beam does for the hybrid's far field):

1. compare --modes fem[,hybrid] at 30 m/s to 0.3 ms: the FEM-only run gets
   fem/erosion = true (its used_parameters.prm), erodes cells at the notch
   (the physical evidence that it could fail: eroded_cells > 0, failure mode
   not "none"), and the screen, report.md, compare.csv and compare.json say
   per mode: FE erosion on (switched on by compare), spring breaking "-",
   can fail yes; the hybrid (when this build runs it) keeps the case's
   erosion off, breaks springs, can fail yes.
2. with --set fem/erosion=false on the command line the FEM-only run keeps
   erosion off, erodes nothing, and every output says it cannot fail.
"""
import csv
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402

SRC_CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
os.makedirs(t.SCRATCH, exist_ok=True)
CASE = os.path.join(t.SCRATCH, "no_erosion.prm")
with open(SRC_CASE) as f:
    text = f.read()
old = "set erosion                    = true"
assert old in text, "tests/studies/small_notched_beam.prm sets fem/erosion"
with open(CASE, "w") as f:
    f.write(text.replace(old, "set erosion                    = false"))
SHORT = ["--set", "run/end time=0.0003", "--set", "run/output interval=0.0001",
         "--set", "striker/velocity=30"]


def compare(out, modes, extra=()):
    start = time.time()
    p = subprocess.run([t.HYBEAM, "compare", CASE, "--modes", ",".join(modes), "--jobs", "2",
                        "--output", out] + SHORT + list(extra),
                       capture_output=True, text=True, timeout=1200)
    print(p.stdout[-3000:], p.stderr[-2000:])
    t.check(p.returncode == 0, f"compare --modes {','.join(modes)} {' '.join(extra)} exits 0 "
            f"(got {p.returncode}; {time.time() - start:.1f} s)")
    root = os.path.join(out, "no_erosion-compare")
    with open(os.path.join(root, "report.md")) as f:
        md = f.read()
    rows, header = {}, None
    for line in md.splitlines():
        if line.startswith("| mode"):
            header = [c.strip() for c in line.strip("|").split("|")]
        elif line.startswith("| ") and header:
            cells = [c.strip() for c in line.strip("|").split("|")]
            rows[cells[0]] = dict(zip(header, cells))
    with open(os.path.join(root, "compare.csv"), newline="") as f:
        csv_rows = {r["mode"]: r for r in csv.DictReader(f)}
    with open(os.path.join(root, "compare.json")) as f:
        js = {m["mode"]: m for m in json.load(f)["modes"]}
    return p.stdout, md, rows, csv_rows, js, root


def erosion_in(folder):
    with open(os.path.join(folder, "used_parameters.prm")) as f:
        in_fem = False
        for line in f:
            s = line.strip()
            if s == "subsection fem":
                in_fem = True
            elif in_fem and s.startswith("set erosion ") and "damage" not in s:
                return s.split("=")[1].split("#")[0].strip()
    return None


def check_mode(mode, out, rows, csv_rows, js, erosion, springs, can_fail, note_part):
    yes = "yes" if can_fail else "no"
    r, c, j = rows.get(mode, {}), csv_rows.get(mode, {}), js.get(mode, {})
    t.check(r.get("FE erosion") == erosion and r.get("spring breaking") == springs and
            r.get("can fail") == yes,
            f"{mode}: report.md FE erosion {r.get('FE erosion')!r}, spring breaking "
            f"{r.get('spring breaking')!r}, can fail {r.get('can fail')!r} (expected {erosion}, "
            f"{springs}, {yes})")
    t.check(c.get("fe_erosion") == erosion and c.get("spring_breaking") == springs and
            c.get("can_fail") == ("true" if can_fail else "false") and
            note_part in c.get("failure_switches", ""),
            f"{mode}: compare.csv says the same ({c.get('fe_erosion')}, {c.get('spring_breaking')}, "
            f"{c.get('can_fail')}, {c.get('failure_switches')!r})")
    t.check(j.get("fe_erosion") == erosion and j.get("spring_breaking") == springs and
            j.get("can_fail") is can_fail and note_part in j.get("failure_switches", ""),
            f"{mode}: compare.json says the same ({j.get('can_fail')}, {j.get('failure_switches')!r})")
    line = f"{mode}: {'can fail' if can_fail else 'cannot fail'} (FE erosion {erosion}, " \
           f"spring breaking {springs})"
    t.check(line in out, f"{mode}: the screen says {line!r}")


modes = ["fem"] + (["hybrid"] if t.mode_runs(CASE, "hybrid") else [])
print(f"modes: {modes}")

# 1. erosion off in the file: compare switches it on for the FEM-only run.
out, md, rows, csv_rows, js, root = compare(os.path.join(t.SCRATCH, "on"), modes)
fem = os.path.join(root, "fem")
s = t.summary(fem)
t.check(erosion_in(fem) == "true", f"fem: used_parameters.prm has fem/erosion = "
        f"{erosion_in(fem)} (the case file: false)")
t.check(s["eroded_cells"] > 0 and s["failure_mode"] != "none",
        f"fem: the run could fail and did: {s['eroded_cells']} eroded cells, "
        f"{s['failure_mode']!r}")
check_mode("fem", out, rows, csv_rows, js, "on", "-", True, "fem/erosion = true for this comparison")
if "hybrid" in modes:
    h = os.path.join(root, "hybrid")
    t.check(erosion_in(h) == "false", f"hybrid: keeps the case's fem/erosion = {erosion_in(h)}")
    check_mode("hybrid", out, rows, csv_rows, js, "off", "on", True, "")

# 2. erosion off on the command line: the FEM-only run cannot fail, and says so.
out, md, rows, csv_rows, js, root = compare(os.path.join(t.SCRATCH, "off"), ["fem"],
                                            ["--set", "fem/erosion=false"])
fem = os.path.join(root, "fem")
s = t.summary(fem)
t.check(erosion_in(fem) == "false" and s["eroded_cells"] == 0 and s["failure_mode"] == "none",
        f"fem with --set fem/erosion=false: erosion {erosion_in(fem)}, {s['eroded_cells']} "
        f"eroded cells, {s['failure_mode']!r}")
check_mode("fem", out, rows, csv_rows, js, "off", "-", False, "cannot fail: fem/erosion = false")
t.check("- fem: cannot fail: fem/erosion = false" in md, "report.md names why fem cannot fail")
t.finish()
