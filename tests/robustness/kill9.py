"""kill -9 during a run leaves a run folder that opens:
solution.pvd parses as XML (it is rewritten through a temporary file and a
rename), ParaView's reader opens it if pvpython is there, and history.h5
opens with h5py and h5dump with the rows up to its last flush (rows are
written in batches followed by H5Fflush, at least every 2 s of wall time);
history.csv ends with a whole row (each row is written whole)."""
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *
import h5py

out = os.path.join(SCRATCH, "out")
cmd = [HYBEAM, case("fem_cantilever/cantilever.prm"), "--output", out, "--overwrite", "--quiet",
       "--set", "output/history interval=1e-6"]
p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
folder = os.path.join(out, "cantilever")
# wait until a few outputs and history flushes have happened
deadline = time.time() + 120
while time.time() < deadline:
    pvd = os.path.join(folder, "solution.pvd")
    if os.path.exists(pvd) and open(pvd).read().count("<DataSet") >= 2:
        break
    time.sleep(0.5)
time.sleep(3.0)
p.send_signal(signal.SIGKILL)
p.wait()
check(p.returncode == -signal.SIGKILL, f"the run was killed with SIGKILL ({p.returncode})")
root = ET.parse(os.path.join(folder, "solution.pvd")).getroot()
n_steps = len(root.findall(".//DataSet"))
check(n_steps >= 2, f"solution.pvd parses after kill -9 and lists {n_steps} steps")
with h5py.File(os.path.join(folder, "history.h5"), "r") as f:
    n = f["time"].shape[0]
    check(n > 0, f"history.h5 opens after kill -9 with {n} rows")
    t = f["time"][:]
    check(all(b > a for a, b in zip(t, t[1:])), "its times increase")
text = open(os.path.join(folder, "history.csv"), "rb").read()
rows = text.split(b"\n")
check(text.endswith(b"\n") and len({r.count(b",") for r in rows[:-1]}) == 1,
      f"history.csv holds only whole rows after kill -9 ({len(rows) - 2} rows, each written by "
      "one write)")
d = subprocess.run(["h5dump", "-H", os.path.join(folder, "history.h5")], capture_output=True)
check(d.returncode == 0, "h5dump opens it too")
pv = shutil.which("pvpython")
if pv:
    script = os.path.join(SCRATCH, "open.py")
    with open(script, "w") as f:
        f.write("from paraview.simple import *\n"
                f"r = PVDReader(FileName=r'{os.path.join(folder, 'solution.pvd')}')\n"
                "r.UpdatePipeline()\nprint('timesteps', len(r.TimestepValues))\n")
    q = subprocess.run([pv, script], capture_output=True, text=True, timeout=300)
    check(q.returncode == 0 and "timesteps" in q.stdout, f"ParaView's PVD reader opens it ({q.stdout.strip()})")
finish()
