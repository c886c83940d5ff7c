"""The study tables in HDF5 and the progress lines (docs/studies.md), on
very short runs of the small notched beam (20 us: nothing fails):

1. ballistic_limit.h5 holds every column of ballistic_limit.csv, with the
   CSV's unit as the dataset's "unit" attribute and the same values; its
   counters are integers, its velocity attributes carry a unit;
2. a plain sweep writes sweep.h5 with every column of sweep.csv (the
   varied entry with its unit from the parameter's documentation, m);
3. every child run prints a start and an end line that names its point
   (v = ... m/s; notch/depth = ... m, v = ... m/s; mode = fem), with the
   runs done and the time left for the whole study.
"""
import csv
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402
import h5py  # noqa: E402

CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
SHORT = ["--set", "run/end time=2e-5", "--set", "run/output interval=2e-5"]


def study(*args, expect=0):
    out = os.path.join(t.SCRATCH, args[0])
    p = subprocess.run([t.HYBEAM, *args, CASE, "--jobs", "2", "--output", out] + SHORT,
                       capture_output=True, text=True, timeout=600)
    print(p.stdout[-3000:], p.stderr[-1500:])
    t.check(p.returncode == expect, f"{' '.join(args)}: exit {p.returncode} (expected {expect})")
    return out, p.stdout


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def check_h5_against_csv(h5_file, csv_file, units_wanted=None):
    """Every CSV column is a dataset ('/' as '.') with the header's unit and
    the same values (numbers to 10 digits, text as it is)."""
    with open(csv_file, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    with h5py.File(h5_file, "r") as h:
        missing = []
        for i, col in enumerate(header):
            name, unit = (col.split(" [")[0], col.split(" [")[1][:-1]) if " [" in col else (col, "1")
            if units_wanted and name in units_wanted:
                unit = units_wanted[name]
            key = name.replace("/", ".")
            if key not in h:
                missing.append(key)
                continue
            d = h[key]
            t.check(text(d.attrs.get("unit")) == unit,
                    f"{os.path.basename(h5_file)}: {key} unit {text(d.attrs.get('unit'))!r} = {unit!r}")
            cells = [r[i] for r in body]
            values = list(d[:])
            if d.dtype.kind == "S":
                same = [text(v) for v in values] == cells
            elif d.dtype.kind == "i":
                # true/false of the CSV as 1/0, an empty cell as -1
                want = [{"true": 1, "false": 0, "": -1}.get(c) if c in ("true", "false", "")
                        else int(float(c)) for c in cells]
                same = [int(v) for v in values] == want
            else:
                same = all((c == "" and math.isnan(v)) or
                           (c != "" and abs(float(c) - v) <= 1e-9 * max(abs(v), 1e-300))
                           for c, v in zip(cells, values))
            t.check(same and len(values) == len(cells),
                    f"{os.path.basename(h5_file)}: {key} ({d.dtype}) holds the CSV's {len(cells)} values")
        t.check(not missing, f"{os.path.basename(h5_file)}: all {len(header)} CSV columns are datasets "
                f"(missing: {missing})")
        return h, header


# 1. A search whose bracket does not close (at 20 us nothing fails): exit 2,
# the two ends in the tables.
out, screen = study("ballistic-limit", "--min", "5", "--max", "65", "--tol", "30", expect=2)
folder = os.path.join(out, "small_notched_beam-ballistic-limit")
check_h5_against_csv(os.path.join(folder, "ballistic_limit.h5"),
                     os.path.join(folder, "ballistic_limit.csv"))
with h5py.File(os.path.join(folder, "ballistic_limit.h5"), "r") as h:
    t.check(all(h[k].dtype.kind == "i" for k in ("eroded_cells", "cached", "through_crack",
                                                   "fails", "exit_code")),
            "ballistic_limit.h5: eroded_cells, cached, through_crack, fails, exit_code are integers")
    t.check(all(text(h.attrs[k + "_unit"]) == "m/s" for k in
                ("min", "max", "tolerance", "v_low", "v_high", "critical_velocity")),
            "ballistic_limit.h5: min, max, tolerance, v_low, v_high, critical_velocity have "
            "unit attributes m/s")
    t.check(text(h.attrs["case"]) == CASE, f"ballistic_limit.h5: case attribute {text(h.attrs['case'])}")
for v in ("5", "65"):
    t.check(re.search(rf"^v = {v} m/s: started \(run [12] of about \d+ of the study; ", screen, re.M),
            f"ballistic-limit: a start line names v = {v} m/s")
    t.check(re.search(rf"^v = {v} m/s: completed \([\d.e+-]+ s\); study: [12] of about \d+ runs "
                      r"done, about [\d.]+ (s|min|h) left$", screen, re.M),
            f"ballistic-limit: an end line names v = {v} m/s, the runs done and the time left")

# 2. A plain sweep of two notch depths. At 20 us the impacts have not
# finished: the sweep continues each point up to its maximum end time
# (4 x 20 us), writes its tables and then says so (exit 2).
out, screen = study("sweep", "--vary", "notch/depth=0.001,0.002", expect=2)
root = os.path.join(out, "small_notched_beam-sweep")
check_h5_against_csv(os.path.join(root, "sweep.h5"), os.path.join(root, "sweep.csv"),
                     units_wanted={"geometry/notch/depth": "m"})
with h5py.File(os.path.join(root, "sweep.h5"), "r") as h:
    t.check(h["geometry.notch.depth"].dtype.kind == "f" and h["eroded_cells"].dtype.kind == "i",
            "sweep.h5: the varied depth is a number column, eroded_cells an integer one")
    points = [text(x) for x in h["point"][:]]
    t.check(points == ["depth=0.001", "depth=0.002"] and
            all(os.path.isdir(os.path.join(root, p)) for p in points),
            f"sweep.h5: the points {points} are the point folders, in order")
for d in ("0.001", "0.002"):
    t.check(re.search(rf"^notch/depth = {d} m: started \(run [12] of 2 of the study; ", screen, re.M),
            f"sweep: a start line names notch/depth = {d} m")
    t.check(re.search(rf"^notch/depth = {d} m: completed \([\d.e+-]+ s\); study: (\d+ of \d+ runs done, "
                      r"about [\d.]+ (s|min|h) left|(\d+) of \3 runs done, no run left)$", screen, re.M),
            f"sweep: an end line names notch/depth = {d} m, the runs done and the time left")

# 3. A sweep of ballistic-limit searches and a compare: the point of each run.
out, screen = study("sweep", "--vary", "notch/depth=0.001,0.002", "--ballistic-limit",
                    "--min", "5", "--max", "65", "--tol", "30", expect=2)
for d in ("0.001", "0.002"):
    for v in ("5", "65"):
        t.check(re.search(rf"^notch/depth = {d} m, v = {v} m/s: completed ", screen, re.M),
                f"ballistic-limit sweep: a line names notch/depth = {d} m, v = {v} m/s")
t.check(os.path.exists(os.path.join(out, "small_notched_beam-sweep", "sweep.h5")),
        "ballistic-limit sweep: sweep.h5 written")
out, screen = study("compare", "--modes", "fem")
t.check(re.search(r"^mode = fem: completed \([\d.e+-]+ s\); study: 1 of 1 runs done, no run left$",
                  screen, re.M),
        "compare: the end line names mode = fem")
t.finish()
