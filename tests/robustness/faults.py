"""Numerical faults stop the run cleanly: a NaN injected into the
velocity field at a given step (test-only parameter checks/inject nan at
step) and a time step forced to collapse (checks/collapse time step at
step) each end with exit code 3, a message that says what happened and
where (step, time; for the NaN also the field and the node's position), and
a readable run folder: solution.pvd is valid XML and its last entry is the
last good state (at or before the time of the last in-memory copy, taken
every checks/good state interval steps and at every output, before the
fault), the checkpoint holds that same state (step and time in
checkpoint/meta.txt, before the fault step), history.h5 opens with h5py and
has the rows up to the fault, summary.json says "numerical fault". An SPH
run with a NaN injected stops the same way, and so do the two FE faults on
two MPI ranks (one checkpoint file per rank). Then the other faults, each
from a real run: an inverted element, an FE node and an SPH particle outside
the domain bounds (a body still tied to its clamps, so not a fragment:
the message says so), the energy balance error past its stop threshold (and the
warning threshold alone, which warns once and goes on). A last step cut short
to end at run/end time is not a collapse."""
import json
import os
import sys
import xml.etree.ElementTree as ET
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *
import h5py

import re

BAR = case("fem_bar_wave/bar_wave.prm")


def run_fault(name, prm, sets, words, ranks=1):
    """Run prm with the --set entries into SCRATCH/name; check exit code 3
    and that stderr names each of words. Returns (process, run folder)."""
    folder = os.path.join(SCRATCH, name, os.path.splitext(os.path.basename(prm))[0])
    cmd = [HYBEAM, prm, "--output", os.path.join(SCRATCH, name), "--overwrite"]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    for x in sets:
        cmd += ["--set", x]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    check(p.returncode == 3, f"{name}: exit code {p.returncode} (expected 3)")
    for w in words:
        check(w in p.stderr, f"{name}: the message names '{w}': {p.stderr.strip()[:300]}")
    return p, folder


SPH = case("sph_notched_beam/notched_beam.prm")
for name, prm, sets, words, fault_step in [
        ("nan", BAR, ["checks/inject nan at step=140", "checks/good state interval=50"],
         ["NaN", "step 140", "FE displacement nan at the node with reference position ("], 140),
        ("collapse", BAR, ["checks/collapse time step at step=30"], ["time step collapsed", "step"],
         None),
        ("nan_sph", SPH, ["checks/inject nan at step=300", "checks/good state interval=100",
                          "run/end time=0.0001"], ["sph: particle", "nan", "step 300"], 300),
        # The same FE faults on two MPI ranks: every rank stops at the same step
        # and the collective writes (output, checkpoint of each rank) complete;
        # the message says which rank found it. The bar wave's driven edge lies
        # on one rank only, so every rank must take part in summing the work
        # of the driven edge, or the run cannot go on on two ranks.
        ("nan_np2", BAR, ["checks/inject nan at step=140", "checks/good state interval=50"],
         ["NaN", "step 140", "FE displacement nan at the node with reference position (",
          "(rank "], 140),
        ("collapse_np2", BAR, ["checks/collapse time step at step=30"],
         ["time step collapsed", "step"], None)]:
    ranks = 2 if name.endswith("_np2") else 1
    p, folder = run_fault(name, prm, sets, words, ranks)
    tree = ET.parse(os.path.join(folder, "solution.pvd"))
    sets_ = tree.getroot().findall(".//DataSet")
    check(len(sets_) >= 2, f"{name}: solution.pvd is valid XML with {len(sets_)} steps")
    last = sets_[-1].get("file")
    check(os.path.exists(os.path.join(folder, last)), f"{name}: the last step's file {last} exists")
    meta = dict(l.split() for l in open(os.path.join(folder, "checkpoint", "meta.txt")))
    good_step, good_time = int(meta["step"]), float(meta["time"])
    last_time = float(sets_[-1].get("timestep"))
    m = re.search(r"at step (\d+)", p.stderr)
    stop_step = int(m.group(1)) if m else -1
    check(0 <= good_step < stop_step, f"{name}: checkpoint of the last good state, step {good_step} "
                                      f"before the fault at step {stop_step}")
    check(abs(last_time - good_time) <= 1e-12 * good_time,
          f"{name}: the last ParaView entry (t = {last_time:.6g} s) is that state "
          f"(t = {good_time:.6g} s)")
    if fault_step:
        interval = int([x for x in sets if "good state interval" in x][0].split("=")[1])
        check(stop_step == fault_step and fault_step - good_step <= interval,
              f"{name}: the good state is at most {interval} steps old ({fault_step - good_step})")
    with h5py.File(os.path.join(folder, "history.h5"), "r") as f:
        n = f["time"].shape[0]
        check(n > 1, f"{name}: history.h5 opens with {n} rows")
    s = json.load(open(os.path.join(folder, "summary.json")))
    check(s["status"] == "numerical fault", f"{name}: summary.json status '{s['status']}'")
    if ranks > 1:
        files = sorted(os.listdir(os.path.join(folder, "checkpoint")))
        check(int(meta["ranks"]) == ranks and
              all(f"rank-{r}-step-{meta['step']}.bin" in files for r in range(ranks)),
              f"{name}: a checkpoint file of each of the {ranks} ranks ({files})")

# The other numerical faults, each from a real run: an inverted element
# with erosion off (a uniform 1e5 m/s toward the left clamp crushes the
# elements next to it in the first step; plane strain, so that the material
# update does not stop first), an FE node and an SPH particle outside the
# domain bounds (margins set small enough that the beam's deflection leaves
# them), and the energy balance error past checks/energy error stop (the bar
# wave starts with a 3.9% error of its still tiny input energy at step 1,
# history.csv; it falls below 0.2% by step 30).
CLAMPED = case("fem_clamped_beam/clamped_beam.prm")
for name, prm, sets, words in [
        ("inverted", CLAMPED, ["stress state=plane strain", "initial velocity/profile=uniform",
                               "initial velocity/velocity=-1e5, 0, 0", "striker/enabled=false",
                               "fem/erosion=false"],
         ["inverted element (J = -", "fem/erosion = false", "step 1"]),
        ("fe_bounds", CLAMPED, ["checks/domain margin=0.001", "run/end time=0.0005"],
         ["FE node with reference position", "outside the domain bounds",
          "checks/domain margin = 0.001", "still tie it to a clamp, so it is not a fragment"]),
        ("sph_bounds", SPH, ["sph/domain margin=0.0001", "run/end time=0.0002"],
         ["sph: particle", "left the domain bounds", "still tie it to an anchor"]),
        ("sph_bounds_checks", SPH, ["checks/domain margin=0.0005", "run/end time=0.0002"],
         ["sph: particle", "left the domain bounds"]),
        ("energy_stop", BAR, ["checks/energy error warning=0.02", "checks/energy error stop=0.03"],
         ["energy balance error", "exceeds checks/energy error stop = 0.03", "step 1,"])]:
    p, folder = run_fault(name, prm, sets, words)
    sets_ = ET.parse(os.path.join(folder, "solution.pvd")).getroot().findall(".//DataSet")
    check(len(sets_) >= 1 and os.path.exists(os.path.join(folder, sets_[-1].get("file"))),
          f"{name}: solution.pvd parses, its last step's file exists")
    meta = dict(l.split() for l in open(os.path.join(folder, "checkpoint", "meta.txt")))
    m = re.search(r"at step (\d+)", p.stderr)
    check(m is not None and int(meta["step"]) < int(m.group(1)),
          f"{name}: checkpoint of step {meta['step']}, before the fault")
    st = json.load(open(os.path.join(folder, "summary.json")))
    check(st["status"] == "numerical fault", f"{name}: summary.json status '{st['status']}'")

# The warning alone: once in the log, and the run goes on to the end.
name = "energy_warning"
folder = os.path.join(SCRATCH, name, "bar_wave")
p = subprocess.run([HYBEAM, BAR, "--output", os.path.join(SCRATCH, name), "--overwrite",
                    "--set", "checks/energy error warning=0.02"],
                   capture_output=True, text=True, timeout=600)
log = open(os.path.join(folder, "log.txt")).read()
check(p.returncode == 0 and log.count("warning: energy balance error") == 1 and
      "exceeds checks/energy error warning = 0.02" in log,
      f"{name}: exit {p.returncode}, {log.count('warning: energy balance error')} warning(s) in the log")
# No false collapse: the last step, cut to end at run/end time, may be far
# shorter than the stable step (here 3e-15 s after 200 steps of 1e-8 s, below
# the collapse threshold of 0.001 x 1e-8 s); the run completes and does not
# stop with "time step collapsed" (a clamped-beam run can end 1.2e-11 s
# after a step).
out = os.path.join(SCRATCH, "last_step_cut")
p = subprocess.run([HYBEAM, BAR, "--output", out, "--overwrite", "--quiet",
                    "--set", "run/maximum time step=1e-8", "--set", "run/end time=2.000000003e-6"],
                   capture_output=True, text=True, timeout=600)
check(p.returncode == 0, f"a last step cut to 3e-15 s to end at run/end time: exit code "
                         f"{p.returncode} (expected 0) {p.stderr.strip()[:200]}")
s = json.load(open(os.path.join(out, "bar_wave", "summary.json")))
check(s["status"] == "completed" and s["steps"] == 201,
      f"it completes: status {s['status']}, {s['steps']} steps (200 of 1e-8 s and the cut one)")
finish()
