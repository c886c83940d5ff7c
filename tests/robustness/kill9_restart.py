"""kill -9 at random moments, each followed by --restart, gives the same
histories as an uninterrupted run: history.csv byte-identical and every
dataset of history.h5 identical (the reference is the uninterrupted run of
the same case; restarts are bitwise, test io.restart).

Every history row is written whole to history.csv; a checkpoint (at the
start, then every run/checkpoint interval of wall time) flushes history.h5,
keeps a copy of it and records the length of both histories, and --restart
cuts history.csv to that length and restores history.h5 from the copy. The
run is killed KILLS times at moments drawn from a fixed seed (5% to 60% of
the uninterrupted run's wall time after each start), restarted after
each kill (a run killed before its first checkpoint is started again with
--overwrite), and then restarted to its end. The FEM cantilever with a short
end time keeps the test short."""
import os
import random
import shutil
import signal
import subprocess
import sys
import time
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *
import h5py

NL = b"\n"

KILLS = int(os.environ.get("HYBEAM_KILLS", "20"))
case_file = case("fem_cantilever/cantilever.prm")
sets = ["run/end time=0.002", "output/history interval=1e-6", "run/output interval=0.0005",
        "run/checkpoint interval=0.05"]
args = sum([["--set", s] for s in sets], [])

t_start = time.time()
A = run(case_file, *sets, name="A")
# The kill moments scale with the run's own wall time (a sanitized build is
# several times slower): from 5% to 60% of an uninterrupted run after each
# start, so kills fall into the setup, the steps and the checkpoints.
wall = time.time() - t_start
print(f"uninterrupted run: {wall:.1f} s")
out = os.path.join(SCRATCH, "B")
B = os.path.join(out, "cantilever")
rng = random.Random(1234)
kills = restarts = fresh = 0
started = False  # a checkpoint exists (the folder can be restarted)
t0 = time.time()
while kills < KILLS:
    if started:
        cmd = [HYBEAM, case_file, "--restart", B, "--quiet"] + args
    else:
        cmd = [HYBEAM, case_file, "--output", out, "--overwrite", "--quiet"] + args
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(rng.uniform(0.05, 0.6) * wall)
    if p.poll() is None:
        p.send_signal(signal.SIGKILL)
        kills += 1
    _, err = p.communicate()
    if p.returncode == 0:
        # The run ended before the kill; start it again from the top.
        started = False
        continue
    if p.returncode not in (-signal.SIGKILL, 0):
        check(False, f"run {kills} exited {p.returncode} before its kill: {err.strip()[-300:]}")
        break
    if started:
        restarts += 1
    else:
        fresh += 1
    started = os.path.exists(os.path.join(B, "checkpoint", "meta.txt"))
    if kills % 5 == 0 and os.path.exists(os.path.join(B, "history.csv")):
        text = open(os.path.join(B, "history.csv"), "rb").read()
        check(text.endswith(b"\n"), f"after kill {kills}: history.csv ends with a whole row "
              f"({text.count(NL) - 1} rows)")
print(f"{kills} kills ({restarts} during restarted runs, {fresh} during fresh ones) in "
      f"{time.time() - t0:.1f} s")
check(restarts >= KILLS // 4, f"{restarts} of the kills hit restarted runs (at least {KILLS // 4})")
# The last run: a restart, or a fresh run if the last kill came before the
# first checkpoint of a fresh run.
last = ["--restart", B] if started else ["--output", out, "--overwrite"]
q = subprocess.run([HYBEAM, case_file, "--quiet"] + last + args,
                   capture_output=True, text=True, timeout=600)
check(q.returncode == 0, f"the last run ({last[0]}) runs to the end (exit {q.returncode}) "
      f"{q.stderr.strip()[-300:]}")
ca = open(os.path.join(A, "history.csv"), "rb").read()
cb = open(os.path.join(B, "history.csv"), "rb").read()
check(ca == cb, f"history.csv byte-identical to the uninterrupted run ({ca.count(NL) - 1} rows "
      f"there, {cb.count(NL) - 1} here)")
with h5py.File(os.path.join(A, "history.h5"), "r") as fa, \
        h5py.File(os.path.join(B, "history.h5"), "r") as fb:
    check(sorted(fa.keys()) == sorted(fb.keys()), "history.h5: the same datasets")
    diff = [k for k in fa.keys() if k not in fb or fa[k].shape != fb[k].shape
            or not (fa[k][:] == fb[k][:]).all()]
    check(not diff, f"history.h5: every dataset identical ({fa['time'].shape[0]} rows; "
          f"differing: {diff[:5]})")
    check(fa["time"].dtype == fb["time"].dtype and fa["step"].dtype == fb["step"].dtype,
          "history.h5: the same types")
finish()
