"""The default hybrid case, cases/notched_beam: a V-notched clamped beam
struck at midspan cracks at the notch. Checks: the run completes; the
energy balance error of the coupled model stays below 1% of the input
energy up to crack initiation (the time of the first broken spring); the
first broken spring lies at the notch root (within 1 mm of (0, 3 mm), the
notch tip; reference: the geometry) and after crack initiation more springs
break (the crack grows). The case runs with the default one-point Q1
segments (hybrid/far field element); the same case with the fem section's
Q2 segments (far field element = fem section) gives the same failure mode
and first broken spring at the notch, the final midspan deflection within
1% (measured 0.05%) and the first break within 2% (measured 0.9%) of the
one-point run (the SPH window and the striker are the same; the segments
only carry the bending), energy balance below 1%. The numerical work is
reported by term (summary.json numerical_work, history columns fe_bulk_viscosity,
fe_hourglass, sph_viscosity, sph_hourglass): the terms add up to the
viscous energy of the balance (1e-9 relative, the same sums), and the SPH
terms (artificial viscosity and hourglass control) take less than 1% of the
input energy in the default case (the criterion of a resolved run whose
answer the numerical terms do not carry; measured 0.33%)."""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

folder = run(case("notched_beam/notched_beam.prm"), "run/output interval=0.0001")
s = summary(folder)
h = history(folder)
t_break = s["first_break_time"]
check(t_break is not None and t_break > 0, f"a spring broke (first at t = {t_break} s)")
if t_break:
    err = max(abs(e) for tt, e in zip(h["time"], h["balance_error"]) if tt <= t_break)
    check(err < 0.01, f"energy balance error up to crack initiation {err:.2e} < 1% of the input")
    x, y = s["first_broken_spring"]
    d = ((x - 0.0) ** 2 + (y - 0.003) ** 2) ** 0.5
    check(d <= 0.001, f"first broken spring at ({x:.4g}, {y:.4g}) m, {1000 * d:.2f} mm from the notch tip")
    check(s["broken_springs"] >= 10, f"{s['broken_springs']} broken springs at the end (crack grows)")
nw = s["numerical_work"]
parts = nw["fe_bulk_viscosity"] + nw["fe_hourglass"] + nw["sph_viscosity"] + nw["sph_hourglass"]
check(abs(parts - s["energy"]["viscous"]) <= 1e-9 * abs(s["energy"]["viscous"]),
      f"numerical work by term {parts:.6g} J = energy.viscous {s['energy']['viscous']:.6g} J")
check(abs(nw["fe_hourglass"] - s["energy"]["hourglass"]) <= 1e-9 * abs(s["energy"]["hourglass"]),
      "numerical_work.fe_hourglass = energy.hourglass")
sph_work = nw["sph_viscosity"] + nw["sph_hourglass"]
check(nw["sph_viscosity"] > 0 and nw["sph_hourglass"] > 0 and sph_work < 0.01 * s["energy"]["input"],
      f"SPH artificial viscosity {nw['sph_viscosity']:.3g} J and hourglass control "
      f"{nw['sph_hourglass']:.3g} J: {100 * sph_work / s['energy']['input']:.2f}% < 1% of the input")
last = {k: h[k][-1] for k in ("fe_bulk_viscosity", "fe_hourglass", "sph_viscosity", "sph_hourglass", "viscous")}
check(abs(sum(last[k] for k in last if k != "viscous") - last["viscous"]) <= 1e-9 * abs(last["viscous"]) + 1e-12,
      "the history's numerical-work columns add up to its viscous column")
# Energy partition (the plastic work per zone adds up): see
# check_energy_partition (tests/lib).
check_energy_partition(s)
p = s["energy_partition"]
check(p["plastic_notch"] > p["plastic_under_striker"],
      f"plastic work in the notch zone ({p['plastic_notch']:.4g} J) exceeds that under the striker "
      f"({p['plastic_under_striker']:.4g} J): the notch zone takes the bending")
print(f"failure mode: {s['failure_mode']}; through crack {s['through_crack']}; "
      f"crack length {s['crack_length']} m")
print(f"wall time {s['wall_time']:.1f} s, {s['steps']} steps, final energy balance error "
      f"{s['energy']['balance_error']:.2e}")

f1 = run(case("notched_beam/notched_beam.prm"), "run/output interval=0.0001",
         "hybrid/far field element=fem section", name="q2_segments")
s1, h1 = summary(f1), history(f1)
print(f"Q2 segments: wall time {s1['wall_time']:.1f} s, {s1['steps']} steps, "
      f"{s1['broken_springs']} broken springs; one-point Q1 segments: wall time "
      f"{s['wall_time']:.1f} s, hourglass work {s['energy']['hourglass']:.3g} J")
check(s1["failure_mode"] == s["failure_mode"],
      f"Q2 segments: failure mode '{s1['failure_mode']}' (one-point Q1: '{s['failure_mode']}')")
x, y = s1["first_broken_spring"]
check(((x - 0.0) ** 2 + (y - 0.003) ** 2) ** 0.5 <= 0.001,
      f"Q2 segments: first broken spring at ({x:.4g}, {y:.4g}) m, at the notch tip")
close(s["final_midspan_deflection"], s1["final_midspan_deflection"], 0.01,
      "one-point Q1 segments: final midspan deflection [m]", "the Q2-segment run of this case")
close(s["first_break_time"], s1["first_break_time"], 0.02,
      "one-point Q1 segments: first break time [s]", "the Q2-segment run of this case")
err = max(abs(e) for e in h1["balance_error"])
check(err < 0.01, f"Q2 segments: energy balance error {err:.2e} < 1% of the input")
finish()
