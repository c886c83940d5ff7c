"""The failure-mode classifier on real runs: it gives the right label on
small cases built to show each mode (docs/studies.md, "Failure modes").

Small, coarse versions of the two representative cases (docs/studies.md,
"The representative beam":
Weldox 460E with its preset Johnson-Cook strength and damage, span 160 mm,
rigid clamps, H = 8 mm, a 1 kg striker), in tests/studies/failure_modes/:
notched_hybrid.prm (cases/notched_beam at dx = 1 mm, 4 Q2 elements through
the thickness) and flawless_hybrid.prm (cases/flawless_beam likewise). Only
the striker velocity, the striker nose and the end time differ between the
runs (and mode=fem with erosion for two FE-only runs); no material constant
or damage threshold is changed. Every run's energy partition adds up to
its input energy within its balance error (check_energy_partition in
tests/lib), including the FE-only runs with eroded elements.

For each run the test checks the label summary.json carries (failure_mode,
through_crack, perforation) and, independently of the classifier, where the
run failed, read from its ParaView output (tests/lib/failure_evidence.py):
the eroded FE cells, the broken springs, the springs stretched past the
kernel support, and the pieces the beam is in at the end. The expected
mode of each run comes from mechanics (comments at each case); the
velocities come from a ladder of the coarse notched model (runs of
2.0 ms: no failure at 10 and 14 m/s, a partial notch crack
at 17, 18 and 19 m/s, through the ligament at 20, 30 and 40 m/s), chosen
inside each band (the partial band is narrow: 18 m/s is its middle).

Coordinates as in HyBeam: x = 0 at midspan, the beam spans y in [0, H], the
striker hits y = H. Points are reference positions.
"""
import os
import sys
import time

sys.path.insert(0, os.path.join(sys.argv[2], "tests", "lib"))
import hybeam_test as t  # noqa: E402
import failure_evidence as fe  # noqa: E402

if fe.available() is not None:
    print(f"skipped: {fe.available()} (needs python3-numpy and python3-paraview)")
    raise SystemExit(77)
import numpy as np  # noqa: E402

CASES = os.path.join(t.SRC, "tests", "studies", "failure_modes")
NOTCHED = os.path.join(CASES, "notched_hybrid.prm")
FLAWLESS = os.path.join(CASES, "flawless_hybrid.prm")
SPAN, H = 0.16, 0.008
DEPTH, WIDTH = 0.003, 0.002       # the V notch at x = 0 on the bottom face
LIGAMENT = H - DEPTH              # 5 mm
DX, EL = 0.001, H / 4             # particle spacing, element height
CLAMP_X = 0.5 * SPAN + 0.01       # a point inside each clamp (|x| = 90 mm)
timings = {}


def run(name, case_file, velocity, end_time, *sets):
    start = time.time()
    folder = t.run(case_file, f"striker/velocity={velocity}", f"run/end time={end_time}",
                   f"run/output interval={end_time}", *sets, name=name)
    timings[name] = time.time() - start
    s = t.summary(folder)
    t.check_energy_partition(s, f"{name}: ")
    ev = fe.FailureEvidence(folder)
    print(f"\n== {name}: {os.path.basename(case_file)} at {velocity} m/s, {end_time * 1e3:g} ms "
          f"{' '.join(sets)} ({timings[name]:.1f} s wall)")
    print(f"   summary: mode {s['failure_mode']!r}, through_crack {s['through_crack']}, "
          f"perforation {s['perforation']}, crack_length {s['crack_length'] * 1e3:.2f} mm, "
          f"failed_points {s['failed_points']}, striker v_y {s['striker_velocity']:.2f} m/s, "
          f"max damage {s['max_damage']:.3f}")
    for z in s["failure_zones"]:
        if z["points"]:
            print(f"   zone {z['name']}: {z['points']} points, coverage {z['coverage']:.3f}")
    if len(ev.failed):
        print(f"   evidence: {len(ev.eroded)} eroded sub-cells, {len(ev.broken)} broken and "
              f"{len(ev.separated)} separated springs; failed x in "
              f"[{ev.failed[:, 0].min() * 1e3:.2f}, {ev.failed[:, 0].max() * 1e3:.2f}] mm, "
              f"y in [{ev.failed[:, 1].min() * 1e3:.2f}, {ev.failed[:, 1].max() * 1e3:.2f}] mm; "
              f"{ev.n_pieces} pieces")
    else:
        print(f"   evidence: no failed material; {ev.n_pieces} piece(s)")
    return s, ev


def label(s, mode, through, perforation):
    t.check(s["failure_mode"] == mode, f"failure_mode {s['failure_mode']!r} == {mode!r}")
    t.check(s["through_crack"] == through, f"through_crack {s['through_crack']} == {through}")
    t.check(s["perforation"] == perforation, f"perforation {s['perforation']} == {perforation}")


def same_piece(ev, a, b):
    return ev.piece_of(*a) == ev.piece_of(*b)


def points_agree(s, ev, n_sub):
    """summary.json's failed_points = eroded cells + broken + separated springs
    of the output (n_sub sub-cells per FE cell)."""
    n = len(ev.eroded) // n_sub + len(ev.broken) + len(ev.separated)
    t.check(s["failed_points"] == n and s["eroded_cells"] == len(ev.eroded) // n_sub and
            s["broken_springs"] == len(ev.broken) and s["separated_springs"] == len(ev.separated),
            f"summary's failed points ({s['failed_points']}: {s['eroded_cells']} eroded cells, "
            f"{s['broken_springs']} broken, {s['separated_springs']} separated springs) are those "
            f"of the output ({n})")


LEFT, RIGHT = (-CLAMP_X, 0.5 * H), (CLAMP_X, 0.5 * H)
TOP_MID = (0.0, H - 0.5 * DX)

# 1. No failure: the notched beam at 10 m/s (50 J). The striker is stopped
# by plastic bending and stretching of the beam at a midspan deflection of
# about 10 mm and bounces back (t ~ 1.8 ms); the ladder puts the first
# notch crack at 17 m/s, so the run ends with the impact over and damage
# well below 1 (0.32 measured).
s, ev = run("none", NOTCHED, 10, 0.0022)
label(s, "none", False, False)
t.check(len(ev.failed) == 0, f"no eroded cell, no broken or separated spring in the output "
        f"({len(ev.eroded)}, {len(ev.broken)}, {len(ev.separated)})")
t.check(ev.n_pieces == 1, f"the beam is one piece ({ev.n_pieces})")
t.check(s["max_damage"] < 1, f"max damage {s['max_damage']:.3f} < 1 (Johnson-Cook)")
t.check(s["striker_velocity"] > 0, f"the striker rebounds: v_y = {s['striker_velocity']:.2f} m/s > 0 "
        "(the impact is over)")

# 2. Partial notch crack: 18 m/s (162 J), in the middle of the partial band
# 17-19 m/s of the ladder. The notch root opens (the springs across it are
# stretched past the kernel support 2h = 2.6 dx and carry no force, at a
# particle damage of about 0.8: at dx = 1 mm the crack opens by separation
# before the damage reaches 1) and the crack stops when the striker
# bounces back: it starts at the root (y = 3 mm), stays in the ligament
# column of the notch and does not reach through.
s, ev = run("notch_partial", NOTCHED, 18, 0.0022)
label(s, "notch crack (partial)", False, False)
t.check(len(ev.failed) > 0, f"failed material in the output ({len(ev.failed)} points)")
if len(ev.failed):
    x, y = ev.failed[:, 0], ev.failed[:, 1]
    t.check(np.all(np.abs(x) <= 0.5 * WIDTH + DX),
            f"every failed point at the notch: |x| <= w/2 + dx = {(0.5 * WIDTH + DX) * 1e3:.1f} mm "
            f"(max {np.abs(x).max() * 1e3:.2f} mm)")
    t.check(y.min() <= DEPTH + 0.5 * DX,
            f"the crack starts at the notch root: lowest failed y {y.min() * 1e3:.2f} mm <= "
            f"{(DEPTH + 0.5 * DX) * 1e3:.1f} mm")
    reach = y.max() + 0.5 * DX - DEPTH
    t.check(reach < 0.9 * LIGAMENT,
            f"the crack reaches {reach * 1e3:.2f} mm into the {LIGAMENT * 1e3:.0f} mm ligament "
            f"(< 90 %, the classifier's through-thickness threshold)")
    t.check(s["crack_length"] < 0.9 * LIGAMENT and s["crack_length"] >= reach - DX,
            f"summary crack_length {s['crack_length'] * 1e3:.2f} mm agrees with the output "
            f"({reach * 1e3:.2f} mm, within dx)")
t.check(same_piece(ev, LEFT, RIGHT) and same_piece(ev, LEFT, TOP_MID),
        "the beam holds: both clamps and the struck face at midspan are one piece")
t.check(s["striker_velocity"] > 0, f"the striker rebounds (v_y = {s['striker_velocity']:.2f} m/s): "
        "the crack is arrested")
points_agree(s, ev, 4)


def through_at_notch(s, ev, tol_x, what):
    """The cut: left and right halves apart, the failed material at the notch
    from the root to the struck face."""
    x, y = ev.failed[:, 0], ev.failed[:, 1]
    t.check(not same_piece(ev, LEFT, RIGHT), f"{what}: the two clamps are in different pieces "
            f"({ev.n_pieces} pieces)")
    t.check(np.all(np.abs(x) <= tol_x),
            f"{what}: every failed point at the notch, |x| <= {tol_x * 1e3:.1f} mm "
            f"(max {np.abs(x).max() * 1e3:.2f} mm)")
    t.check(y.min() <= DEPTH + 0.5 * DX and y.max() >= H - EL,
            f"{what}: failed from the notch root to the struck face (y {y.min() * 1e3:.2f} .. "
            f"{y.max() * 1e3:.2f} mm)")
    t.check(abs(s["crack_length"] - LIGAMENT) < 1e-9,
            f"{what}: crack_length {s['crack_length'] * 1e3:.2f} mm = the ligament")
    t.check(s["striker_velocity"] < -0.5 * 60,
            f"{what}: the striker goes on through the opened beam (v_y = "
            f"{s['striker_velocity']:.1f} m/s, more than half of -60)")


# 3. Through-thickness notch crack: the case's own 60 m/s (1.8 kJ), 0.6 ms.
# The hinge at the notch takes the bending and the membrane tension; the
# crack runs from the root up through the ligament (the default case at
# dx = 0.5 mm: first break at 0.37 ms, cases/notched_beam/README.md), the two
# halves swing apart and the striker passes between them: perforation.
s, ev = run("notch_through", NOTCHED, 60, 0.0006)
label(s, "notch crack (through-thickness)", True, True)
through_at_notch(s, ev, 0.5 * WIDTH + DX, "SPH")
t.check(len(ev.eroded) == 0, "no FE cell eroded (erosion is off in this case)")
points_agree(s, ev, 4)

# 4. The same with FE only and erosion on (the classifier on eroded cells of
# 2 mm): eroded cells only in the notch's column (half width plus one
# element).
s, ev = run("notch_through_fem", NOTCHED, 60, 0.0006, "mode=fem", "fem/erosion=true")
label(s, "notch crack (through-thickness)", True, True)
through_at_notch(s, ev, 0.5 * WIDTH + EL, "FE")
points_agree(s, ev, 4)


def torn_at_supports(s, ev, what):
    x = ev.eroded[:, 0] if len(ev.eroded) else np.zeros(0)
    near = np.abs(np.abs(x) - 0.5 * SPAN) <= EL
    t.check(len(x) > 0 and np.all(near),
            f"{what}: every eroded cell within one element ({EL * 1e3:.0f} mm) of a support "
            f"(|x| {np.abs(x).min() * 1e3:.2f} .. {np.abs(x).max() * 1e3:.2f} mm)" if len(x) else
            f"{what}: eroded cells at the supports (none)")
    for side, sign in (("left", -1), ("right", 1)):
        ys = ev.eroded[np.sign(x) == sign, 1] if len(x) else np.zeros(0)
        t.check(len(ys) > 0 and ys.min() <= 0.25 * H and ys.max() >= 0.75 * H,
                f"{what}: eroded through the thickness at the {side} support (y "
                f"{ys.min() * 1e3:.2f} .. {ys.max() * 1e3:.2f} mm)" if len(ys) else
                f"{what}: eroded at the {side} support (none)")
    t.check(not same_piece(ev, LEFT, TOP_MID) and not same_piece(ev, RIGHT, TOP_MID),
            f"{what}: the middle of the beam has come off both clamps ({ev.n_pieces} pieces)")
    t.check(len(ev.broken) + len(ev.separated) == 0, f"{what}: nothing failed under the striker")
    t.check(s["striker_velocity"] < 0, f"{what}: the striker goes on down with the torn-off "
            f"middle (v_y = {s['striker_velocity']:.1f} m/s): perforation")


# 5. Tearing at the supports: the flawless beam's own case (round nose,
# 40 m/s, 800 J), 1.2 ms. A clamped beam under a mass impact takes the load
# by plastic hinges at the clamps and midspan and then by membrane tension;
# bending and stretching add up at the rigid clamp edges, where the beam
# tears (Jones, Structural Impact; mode II, tensile tearing at the supports,
# of clamped beams under impulsive loads, Menkes & Opat 1973).
# The default-resolution case tears there too (cases/flawless_beam/README.md).
# Hybrid: the eroded FE cells (one-point Q1 on the nodes of the case's Q2
# cells) are 1 mm, as the bins (the particle spacing).
s, ev = run("tearing", FLAWLESS, 40, 0.0012)
label(s, "tearing at support", True, True)
torn_at_supports(s, ev, "hybrid")
points_agree(s, ev, 1)  # one-point Q1 segments: one output cell per cell

# 6. Tearing with FE only: a wide flat striker (40 mm) spreads the load
# along the span, so the support moments are the largest and no hinge forms
# under the striker's edges; 60 m/s (1.8 kJ), 1.2 ms.
s, ev = run("tearing_fem", FLAWLESS, 60, 0.0012, "mode=fem", "striker/nose=flat",
            "striker/width=0.04")
label(s, "tearing at support", True, True)
torn_at_supports(s, ev, "FE")
points_agree(s, ev, 4)

# 7. Punching: a narrow flat striker (4 mm, half width a = 2 mm, a/H = 1/4)
# at 200 m/s (20 kJ), 0.4 ms. The beam has no time to bend before the shear
# under the striker's edges cuts a plug out through the thickness (shear
# plugging by blunt projectiles, as in Weldox 460 E plates: Borvik et al.,
# Int. J. Impact Eng. 28, 2003); the plug leaves with the striker, which
# keeps most of its speed. The full-resolution case punches with this
# striker from 118-125 m/s (cases/flawless_beam/README.md).
A = 0.002
s, ev = run("punching", FLAWLESS, 200, 0.0004, "striker/nose=flat", "striker/width=0.004")
label(s, "punching under striker", True, True)
if len(ev.failed):
    x, y = ev.failed[:, 0], ev.failed[:, 1]
    # (a few springs inside the plug, which is crushed, may be stretched
    # apart too: 2 of 110 in a run of this case)
    band = (np.abs(x) >= A - 1e-6) & (np.abs(x) <= A + 2 * DX + 1e-6)
    t.check(band.mean() >= 0.9 and np.all(np.abs(x) <= A + 2 * DX + 1e-6),
            f"the failed points lie in shear bands at the striker's edges: {band.sum()} of "
            f"{len(x)} (>= 90 %) at a <= |x| <= a + 2 dx, none beyond (|x| "
            f"{np.abs(x).min() * 1e3:.2f} .. {np.abs(x).max() * 1e3:.2f} mm)")
    for side, sign in (("left", -1), ("right", 1)):
        ys = y[np.sign(x) == sign]
        t.check(len(ys) > 0 and ys.min() <= DX and ys.max() >= H - DX,
                f"the {side} band runs through the thickness (y {ys.min() * 1e3:.2f} .. "
                f"{ys.max() * 1e3:.2f} mm)" if len(ys) else f"a {side} band (none)")
plug = (0.0, 0.5 * H)
t.check(not same_piece(ev, plug, LEFT) and not same_piece(ev, plug, RIGHT),
        f"the plug under the striker has come off the beam ({ev.n_pieces} pieces; plug from "
        f"x = {ev.piece_extent(*plug)[0] * 1e3:.1f} to {ev.piece_extent(*plug)[1] * 1e3:.1f} mm)")
t.check(same_piece(ev, LEFT, (-A - 3 * DX, 0.5 * H)) and same_piece(ev, RIGHT, (A + 3 * DX, 0.5 * H)),
        "the beam beside the hole still hangs on its clamp (no tearing at the supports)")
t.check(len(ev.eroded) == 0, f"no FE cell eroded ({len(ev.eroded)} sub-cells)")
t.check(-s["striker_velocity"] > 0.9 * 200,
        f"the striker exits with {-s['striker_velocity']:.1f} m/s (> 90 % of 200 m/s)")
h = t.history(os.path.join(t.SCRATCH, "punching", "flawless_hybrid"))
print(f"   striker nose at the end y = {h['striker_y'][-1] * 1e3:.1f} mm")
points_agree(s, ev, 4)

print("\nwall times: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()) +
      f"; total {sum(timings.values()):.1f} s")
t.finish()
