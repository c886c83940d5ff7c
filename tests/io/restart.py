"""Checkpoint and restart: a run stopped by SIGTERM at mid-time
(exit code 4, checkpoint written) and continued with --restart gives the
same histories and final state as an uninterrupted run: bitwise (the
checkpoint stores every time-dependent value in binary and the mesh and
particle lattice are rebuilt deterministically). history.csv must be
byte-identical, history.h5 must hold the same values without duplicate
times, solution.pvd the same steps without duplicates. In the FEM-only,
SPH-only and hybrid modes (the SPH runs use a fixed number of threads only
through the default; results do not depend on it, tests/sph), and FEM-only
with the one-point Q1 element (hourglass states). A checkpoint
of an older format is refused with a clear message (FEM mode)."""
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *
import h5py


def old_format_check(case_file, B, args):
    """A checkpoint of an older format (the magic "HyBeam04": format 4, without
    the beam's peak kinetic energy of the impact rule) is refused with a clear
    message, a non-zero exit, and the run folder left as it was."""
    C = B + "-old-format"
    shutil.rmtree(C, ignore_errors=True)
    shutil.copytree(B, C)
    step = open(os.path.join(C, "checkpoint", "meta.txt")).read().split()[1]
    name = os.path.join(C, "checkpoint", f"rank-0-step-{step}.bin")
    with open(name, "r+b") as f:
        magic = f.read(8)
        check(magic == b"60maeByH", f"the checkpoint starts with the magic HyBeam06 ({magic!r})")
        f.seek(0)
        f.write(b"40maeByH")
    before = open(os.path.join(C, "history.csv")).read()
    q = subprocess.run([HYBEAM, case_file, "--restart", C, "--quiet"] + args,
                       capture_output=True, text=True, timeout=600)
    check(q.returncode != 0 and "written by another version of HyBeam (checkpoint format 4"
          in q.stderr, f"old checkpoint format: exit {q.returncode}, {q.stderr.strip()[-300:]}")
    check(open(os.path.join(C, "history.csv")).read() == before,
          "old checkpoint format: history.csv of the run folder unchanged")
    shutil.rmtree(C, ignore_errors=True)


def restart_check(mode, case_file, sets, n_rows, stem, tag=None):
    """Run A uninterrupted; run B stopped by SIGTERM after about 30% of its
    n_rows history rows, then restarted; compare the two. tag names the
    variant (default: the mode)."""
    tag = tag or mode
    print(f"--- {tag}")
    sets = sets + [f"mode={mode}"]
    args = sum([["--set", s] for s in sets], [])
    end_time = float([s for s in sets if s.startswith("run/end time=")][0].split("=")[1])
    A = run(case_file, *sets, name="A-" + tag)

    outB = os.path.join(SCRATCH, "B-" + tag)
    B = os.path.join(outB, run_folder_name(case_file, sets))
    shutil.rmtree(outB, ignore_errors=True)  # no history.csv of an earlier test run
    p = subprocess.Popen([HYBEAM, case_file, "--output", outB, "--overwrite", "--quiet"] + args,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 600
    while time.time() < deadline and p.poll() is None:
        try:
            rows = sum(1 for _ in open(os.path.join(B, "history.csv"))) - 1
        except FileNotFoundError:
            rows = 0
        if rows > 0.3 * n_rows:
            break
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate()
    check(p.returncode == 4, f"{tag}: SIGTERM: exit code {p.returncode} (expected 4): "
          f"{err.strip()[-200:]}")
    meta = os.path.join(B, "checkpoint", "meta.txt")
    check(os.path.exists(meta), f"{tag}: a checkpoint was written")
    if not os.path.exists(meta):
        return
    if tag == "fem":
        old_format_check(case_file, B, args)
    t_stop = float(open(meta).read().split()[3])
    print(f"stopped at t = {t_stop:.6g} s of {end_time:g} s")
    check(0 < t_stop < end_time, f"{tag}: the run was stopped before its end")
    q = subprocess.run([HYBEAM, case_file, "--restart", B, "--quiet"] + args,
                       capture_output=True, text=True, timeout=600)
    check(q.returncode == 0, f"{tag}: --restart: exit code {q.returncode} {q.stderr.strip()[-200:]}")

    check(open(os.path.join(A, "history.csv")).read() == open(os.path.join(B, "history.csv")).read(),
          f"{tag}: history.csv of the restarted run is byte-identical to the uninterrupted one")
    with h5py.File(os.path.join(A, "history.h5"), "r") as fa, \
            h5py.File(os.path.join(B, "history.h5"), "r") as fb:
        ta, tb = fa["time"][:], fb["time"][:]
        check(len(ta) == len(tb) and all(b2 > b1 for b1, b2 in zip(tb, tb[1:])),
              f"{tag}: history.h5: {len(tb)} rows, times strictly increasing (no duplicates)")
        same = all((fa[k][:] == fb[k][:]).all() for k in fa.keys())
        check(same, f"{tag}: history.h5: every dataset identical to the uninterrupted run")
    pa = [d.get("timestep") for d in ET.parse(os.path.join(A, "solution.pvd")).getroot().iter("DataSet")]
    pb = [d.get("timestep") for d in ET.parse(os.path.join(B, "solution.pvd")).getroot().iter("DataSet")]
    check(pa == pb and len(set(pb)) == len(pb),
          f"{tag}: solution.pvd: the same {len(pb)} steps, no duplicates")
    sa, sb = summary(A), summary(B)
    for key in ("final_midspan_deflection", "broken_springs", "max_plastic_strain"):
        check(sa[key] == sb[key], f"{tag}: {key} identical ({sb[key]})")
    fa_last = sorted(os.listdir(os.path.join(A, "steps")))[-1]
    fb_last = sorted(os.listdir(os.path.join(B, "steps")))[-1]
    check(fa_last == fb_last, f"{tag}: the same last output step ({fb_last})")


restart_check("fem", case("fem_clamped_beam/clamped_beam.prm"),
              ["run/end time=0.0015", "output/history interval=1e-5", "run/output interval=0.0003"],
              151, "clamped_beam")
# One-point Q1 (its hourglass stresses are part of the state).
restart_check("fem", case("fem_clamped_beam/clamped_beam.prm"),
              ["run/end time=0.0015", "output/history interval=1e-5", "run/output interval=0.0003",
               "fem/degree=1", "fem/quadrature=reduced", "fem/elements through thickness=8"],
              151, "clamped_beam", tag="fem-one-point-q1")
# SPH-only and hybrid: the notched beam (pseudo-spring SPH with damage).
for mode in ("sph", "hybrid"):
    restart_check(mode, case("notched_beam/notched_beam.prm"),
                  ["run/end time=0.0001", "output/history interval=1e-6",
                   "run/output interval=0.00002"], 101, "notched_beam")
finish()
