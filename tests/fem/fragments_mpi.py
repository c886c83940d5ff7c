"""FE fragments on several MPI ranks (docs/studies.md, "Fragments and
perforation"): the small coarse notched beam of tests/studies, FEM-only
with 8 elements through the thickness, struck at 90 m/s to 1.2 ms: the
striker punches a plug out (retired when it leaves the domain box) and the
two halves of the beam tear off their clamps (detached, still inside the
box at the end). On 1, 2 and 3 ranks (the plug and the halves lie across
the rank boundaries of the partition p4est gives) the run completes with
the same fragment: retired at the same time, the same mass, velocity and
energies within 1e-9 relative (the sums run in partition order, so they
agree to round-off, about 1e-14 here), and the same detached pieces
(count, masses, velocities). Mirror symmetry of the beam about midspan is
a reference of its own: the two halves have equal masses and opposite x
velocities (within 1e-9 relative). The energy balance closes within 1%."""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

CASE = os.path.join(SRC, "tests", "studies", "small_notched_beam.prm")
sets = ["mode=fem", "run/end time=0.0012", "striker/velocity=90",
        "fem/elements through thickness=8"]


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


runs = {}
for np_ in (1, 2, 3):
    s = summary(run(CASE, *sets, name=f"np{np_}", mpi=np_ if np_ > 1 else 0, timeout=600))
    fr = s["fragments"]
    print(f"{np_} rank(s): {fr['count']} fragment(s) {[(f['time'], f['mass']) for f in fr['list']]}"
          f", detached {[(p['mass'], p['velocity']) for p in fr['detached']['list']]}")
    check(s["status"] == "completed" and fr["count"] == 1,
          f"{np_} rank(s): completed with one fragment retired ({fr['count']})")
    check(abs(s["energy"]["balance_error"]) < 0.01,
          f"{np_} rank(s): energy balance error {s['energy']['balance_error']:.2e} < 1%")
    runs[np_] = fr

ref = runs[1]
halves = ref["detached"]["list"]
check(ref["detached"]["count"] == 2 and rel(halves[0]["mass"], halves[1]["mass"]) < 1e-9 and
      rel(halves[0]["velocity"][0], -halves[1]["velocity"][0]) < 1e-9,
      f"1 rank: two detached halves of equal mass ({halves[0]['mass']*1e3:.4f} g, "
      f"{halves[1]['mass']*1e3:.4f} g) moving apart ({halves[0]['velocity'][0]:.3f}, "
      f"{halves[1]['velocity'][0]:.3f} m/s)")
for np_ in (2, 3):
    fr = runs[np_]
    a, b = ref["list"][0], fr["list"][0]
    check(rel(a["time"], b["time"]) < 1e-12 and rel(a["mass"], b["mass"]) < 1e-9 and
          rel(a["velocity"][1], b["velocity"][1]) < 1e-9 and
          rel(a["kinetic_energy"], b["kinetic_energy"]) < 1e-9 and
          rel(a["internal_energy"], b["internal_energy"]) < 1e-9 and a["points"] == b["points"],
          f"{np_} ranks: the same fragment as on 1 (t {b['time']:.6e} s, mass {b['mass']:.6e} kg, "
          f"v_y {b['velocity'][1]:.6f} m/s, {b['points']} cells)")
    d = fr["detached"]["list"]
    check(len(d) == len(halves) and all(
        rel(p["mass"], q["mass"]) < 1e-9 and rel(p["velocity"][0], q["velocity"][0]) < 1e-9
        for p, q in zip(d, halves)),
          f"{np_} ranks: the same detached pieces as on 1 ({[p['mass'] for p in d]})")
finish()
