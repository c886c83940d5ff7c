"""Numerical faults stop the run cleanly (issue 9): a NaN injected into the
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
run with a NaN injected stops the same way."""
import json
import os
import sys
import xml.etree.ElementTree as ET
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *
import h5py

import re

BAR = case("fem_bar_wave/bar_wave.prm")
SPH = case("sph_notched_beam/notched_beam.prm")
for name, prm, sets, words, fault_step in [
        ("nan", BAR, ["checks/inject nan at step=140", "checks/good state interval=50"],
         ["NaN", "step 140", "FE displacement nan at the node with reference position ("], 140),
        ("collapse", BAR, ["checks/collapse time step at step=30"], ["time step collapsed", "step"],
         None),
        ("nan_sph", SPH, ["checks/inject nan at step=300", "checks/good state interval=100",
                          "run/end time=0.0001"], ["sph: particle", "nan", "step 300"], 300)]:
    folder = os.path.join(SCRATCH, name, os.path.splitext(os.path.basename(prm))[0])
    cmd = [HYBEAM, prm, "--output", os.path.join(SCRATCH, name), "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    check(p.returncode == 3, f"{name}: exit code {p.returncode} (expected 3)")
    for w in words:
        check(w in p.stderr, f"{name}: the message names '{w}': {p.stderr.strip()[:200]}")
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
finish()
