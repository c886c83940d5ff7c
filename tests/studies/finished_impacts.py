"""Studies judge finished impacts only (docs/studies.md, "When an impact is
finished"), on the small coarse notched beam of tests/studies:

1. summary.json "impact" of a run whose striker rebounds (15 m/s to 0.6 ms)
   and of one cut short (15 m/s to 0.1 ms, the striker still pushing the
   beam down). The reference is the run's own history.csv, written at every
   step here (history interval below the time step), so the peak of the
   beam's kinetic energy over the rows is the peak the run tracked: the
   fractions must agree to 1e-6 (history.csv prints 12 digits), the
   striker velocity to 1e-9 relative; the verdict must follow the rule of
   docs/studies.md from those numbers.
2. A ballistic-limit search whose end time (0.2 ms) is too short: neither
   end has failed or finished by then. A run to 0.2 ms at 25 m/s (the
   --max end) has no through crack, so the search without the impact rule
   would have stopped with "holds at --max". With --max-end-time 0.2 ms
   the search refuses, exit 2, naming the run and --max-end-time; started
   again with the default (4 x 0.2 ms) it continues both runs from their
   checkpoints until 15 m/s has finished (holds) and 25 m/s cracks through
   (fails): bracket [15, 25]. A continued run agrees with a run straight to
   the same end time, and its history has every row once. Not bitwise: a
   part that ends at its end time cuts its last step short, which the
   straight run does not (the restart itself is bitwise, docs/user_guide.md);
   so to the time-step error: 1e-3 relative in the final deflection and the
   largest plastic strain, 1e-3 of the initial speed in the final striker
   velocity (measured: 5e-5, 6e-5 and 4e-5 at 25 m/s, where the crack
   amplifies the difference; 4e-10 without a crack at 15 m/s), the same
   eroded cells and through crack.
"""
import csv
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402

CASE = os.path.join(t.SRC, "tests", "studies", "small_notched_beam.prm")
LIMIT = 0.1  # checks/impact end kinetic fraction, the default
TOL_V = 0.05  # "moves with the beam": within 5 % of the initial speed


def history_rows(folder):
    with open(os.path.join(folder, "history.csv")) as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    return [dict(zip(names, map(float, r))) for r in rows[1:]]


def check_impact(folder, v0, want_finished, what):
    s = t.summary(folder)
    imp = s.get("impact")
    t.check(isinstance(imp, dict), f"{what}: summary.json has an 'impact' object")
    if not isinstance(imp, dict):
        return None
    print(json.dumps(imp, indent=1))
    rows = history_rows(folder)
    last = rows[-1]
    t.check(abs(last["time"] - s["time"]) <= 1e-12, f"{what}: the last history row is the end "
            f"({last['time']:.6g} s vs {s['time']:.6g} s)")
    peak = max(r["kinetic"] for r in rows)
    beam_frac = last["kinetic"] / peak
    vy = last["striker_vy"]
    t.check(abs(imp["striker_velocity"] - vy) <= 1e-9 * abs(vy),
            f"{what}: impact.striker_velocity {imp['striker_velocity']:.10g} = history "
            f"striker_vy {vy:.10g} (1e-9 relative)")
    t.check(abs(imp["beam_kinetic_fraction"] - beam_frac) <= 1e-6 * max(beam_frac, 1e-3),
            f"{what}: impact.beam_kinetic_fraction {imp['beam_kinetic_fraction']:.8g} = last "
            f"kinetic / its peak over the history rows {beam_frac:.8g} (1e-6)")
    t.check(imp["kinetic_fraction_limit"] == LIMIT,
            f"{what}: kinetic_fraction_limit {imp['kinetic_fraction_limit']} is the default {LIMIT}")
    # The verdict by the rule of docs/studies.md from these numbers.
    vb = imp["beam_velocity_under_striker"]
    if vy > 0:
        state, frac = "rebounded", beam_frac
    elif vb is not None and abs(vy - vb) <= TOL_V * v0:
        state, frac = "moves with the beam", (last["kinetic"] + last["striker_kinetic"]) / peak
    else:
        state, frac = "moves into the beam", (last["kinetic"] + last["striker_kinetic"]) / peak
    finished = state != "moves into the beam" and frac <= LIMIT
    t.check(imp["striker"] == state, f"{what}: striker {imp['striker']!r} is {state!r} "
            f"(v_y {vy:.4g} m/s, beam under it {vb} m/s)")
    t.check(abs(imp["kinetic_fraction"] - frac) <= 1e-6 * max(frac, 1e-3),
            f"{what}: kinetic_fraction {imp['kinetic_fraction']:.6g} = {frac:.6g} from the history")
    t.check(imp["finished"] == finished == want_finished,
            f"{what}: finished = {imp['finished']} (rule from the history: {finished}; "
            f"expected {want_finished}): {imp['reason']}")
    t.check(len(imp["reason"]) > 20, f"{what}: the reason says why: {imp['reason']!r}")
    return s


start = time.time()
# 1. A run that rebounds, and one cut short. History at every step.
every_step = "output/history interval=5e-8"
reb = t.run(CASE, "striker/velocity=15", "run/end time=0.0006", "run/output interval=0.0003",
            every_step, "run/name=rebound", name="rebound")
reb = os.path.join(os.path.dirname(reb), "rebound")
check_impact(reb, 15.0, True, "15 m/s to 0.6 ms")
t.check(t.summary(reb)["impact"]["striker"] == "rebounded", "15 m/s to 0.6 ms: the striker "
        "rebounded")
short = t.run(CASE, "striker/velocity=15", "run/end time=0.0001", "run/output interval=0.00005",
              every_step, "run/name=short", name="short")
short = os.path.join(os.path.dirname(short), "short")
s = check_impact(short, 15.0, False, "15 m/s to 0.1 ms")
if s:
    t.check(s["impact"]["striker_velocity"] < -0.5 * 15 and not s["through_crack"],
            f"15 m/s to 0.1 ms: cut short, the striker still moves down at "
            f"{s['impact']['striker_velocity']:.3g} m/s, no crack")
t_summary = time.time() - start

# 2. The search with a too short end time.
OUT = os.path.join(t.SCRATCH, "search")
FOLDER = os.path.join(OUT, "small_notched_beam-ballistic-limit")
SHORT = ["--set", "run/end time=0.0002", "--set", "run/output interval=0.0001"]
CMD = [t.HYBEAM, "ballistic-limit", CASE, "--min", "15", "--max", "25", "--tol", "10",
       "--jobs", "2", "--output", OUT] + SHORT

# The premise: at 0.2 ms the 25 m/s run has not failed, nor finished.
pre = t.run(CASE, "striker/velocity=25", "run/end time=0.0002", "run/output interval=0.0001",
            "run/name=premise", name="premise")
pre = t.summary(os.path.join(os.path.dirname(pre), "premise"))
t.check(not pre["through_crack"] and not pre["impact"]["finished"],
        f"25 m/s to 0.2 ms: through_crack {pre['through_crack']}, impact finished "
        f"{pre['impact']['finished']} (without the rule a false 'holds' at --max)")

start = time.time()
p = subprocess.run(CMD + ["--max-end-time", "0.0002"], capture_output=True, text=True,
                   timeout=600)
t_refuse = time.time() - start
print(p.stdout[-3000:], p.stderr[-2000:])
t.check(p.returncode == 2 and "--max-end-time" in p.stderr and
        "impact had not finished" in p.stderr and os.path.join(FOLDER, "v_15") in p.stderr,
        f"--max-end-time = end time: the search refuses with exit 2 naming the run and "
        f"--max-end-time (got {p.returncode}; {t_refuse:.1f} s): {p.stderr.strip()[-400:]}")
with open(os.path.join(FOLDER, "ballistic_limit.json")) as f:
    res = json.load(f)
t.check(res["state"] == "stopped: an impact did not finish by the maximum end time",
        f"ballistic_limit.json state {res['state']!r}")
with open(os.path.join(FOLDER, "ballistic_limit.csv"), newline="") as f:
    rows = list(csv.DictReader(f))
t.check(len(rows) == 2 and all(r["outcome"] == "unfinished" and r["impact_finished"] == "false"
                               for r in rows),
        f"both ends are 'unfinished' in the table: {[(r['velocity [m/s]'], r['outcome']) for r in rows]}")

start = time.time()
q = subprocess.run(CMD, capture_output=True, text=True, timeout=1200)
t_search = time.time() - start
print(q.stdout[-4000:], q.stderr[-2000:])
t.check(q.returncode == 0, f"with the default --max-end-time the search ends (exit "
        f"{q.returncode}; {t_search:.1f} s)")
for v in ("15", "25"):
    t.check(f"v_{v}: completed earlier, not rerun" in q.stdout and
            f"v_{v}: did not fail, but its impact has not finished at t = 0.0002 s" in q.stdout,
            f"v_{v}: the earlier unfinished run is continued, not rerun from the start")
with open(os.path.join(FOLDER, "ballistic_limit.json")) as f:
    res = json.load(f)
t.check(res["state"] == "converged" and res["v_low"] == 15 and res["v_high"] == 25,
        f"bracket [{res['v_low']}, {res['v_high']}] m/s, state {res['state']!r}")
with open(os.path.join(FOLDER, "ballistic_limit.csv"), newline="") as f:
    rows = {r["velocity [m/s]"]: r for r in csv.DictReader(f)}
for v, outcome in (("15", "holds"), ("25", "fails")):
    r = rows.get(v, {})
    folder = os.path.join(FOLDER, "v_" + v)
    s = t.summary(folder)
    t.check(r.get("outcome") == outcome and int(r.get("continued", 0)) >= 1 and
            float(r["end_time [s]"]) == s["time"] > 0.0002,
            f"v_{v}: {r.get('outcome')} after {r.get('continued')} continuation(s), to "
            f"t = {s['time']:.3g} s (expected {outcome}, > 0.2 ms)")
    if outcome == "holds":
        t.check(s["impact"]["finished"] and not s["through_crack"],
                f"v_{v}: holds with a finished impact: {s['impact']['reason']}")
    else:
        t.check(s["through_crack"], f"v_{v}: fails by a through crack ({s['failure_mode']})")
    hist = history_rows(folder)
    times = [h["time"] for h in hist]
    t.check(times[0] == 0 and all(b > a for a, b in zip(times, times[1:])) and
            abs(times[-1] - s["time"]) <= 1e-12,
            f"v_{v}: history.csv from 0 to {times[-1]:.3g} s, every row once ({len(times)} rows)")
    with open(os.path.join(folder, "log.txt")) as f:
        n_restart = f.read().count("--- restart ---")
    t.check(n_restart == int(r.get("continued", -1)),
            f"v_{v}: log.txt marks {n_restart} restart(s), the table {r.get('continued')}")
    # The same run straight to the end time it reached.
    ref = t.run(CASE, f"striker/velocity={v}", f"run/end time={s['time']}",
                "run/output interval=0.0001", f"run/name=ref{v}", name="ref" + v)
    ref = t.summary(os.path.join(os.path.dirname(ref), "ref" + v))
    for key, tol in (("final_midspan_deflection", 1e-3 * abs(ref["final_midspan_deflection"])),
                     ("max_plastic_strain", 1e-3 * ref["max_plastic_strain"]),
                     ("striker_velocity", 1e-3 * float(v)),
                     ("eroded_cells", 0), ("through_crack", 0)):
        a, b = s[key], ref[key]
        t.check(abs(a - b) <= tol, f"v_{v}: continued {key} {a:.10g} = straight run {b:.10g} "
                f"(within {tol:.3g})")
    t.check(s["impact"]["finished"] == ref["impact"]["finished"],
            f"v_{v}: impact finished {s['impact']['finished']} as in the straight run")
# 3. The same command again: every run is known (continued ones too), none is started, and
# the table still counts the continuations.
r3 = subprocess.run(CMD, capture_output=True, text=True, timeout=600)
print(r3.stdout[-2000:])
with open(os.path.join(FOLDER, "ballistic_limit.csv"), newline="") as f:
    again = {r["velocity [m/s]"]: r for r in csv.DictReader(f)}
t.check(r3.returncode == 0 and "started" not in r3.stdout and "continuing" not in r3.stdout and
        all(again[v]["continued"] == rows[v]["continued"] and again[v]["cached"] == "1"
            for v in ("15", "25")),
        f"run again: exit {r3.returncode}, nothing started or continued, continuations "
        f"{[again[v]['continued'] for v in ('15', '25')]} kept")
print(f"timings: summaries {t_summary:.1f} s, refusal {t_refuse:.1f} s, search {t_search:.1f} s")
t.finish()
