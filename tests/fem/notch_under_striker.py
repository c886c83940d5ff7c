"""FEM-only cases/notch_under_striker: a 1 kg round nose at 60 m/s lands on
a V notch (2 mm deep, 1 mm wide) in the struck face and closes it.

- With only the two columns across the notch that the fine size gives
  (`fem/elements across v notch = 0`), the vertical V map leaves chevron
  slivers under the root; as the nose closes the V they fold and the
  plane-stress update gives up (about 31 us). That must stop the run as a
  numerical fault (exit 3) that names the element, at the notch root, with
  the last good state written to the ParaView series (not only the start).
- With the default 4 columns the same impact runs on through the closing
  of the V to 0.1 ms with the energy balance error below 1e-3 (the whole
  0.6 ms run ends at 6e-4 with a through crack, docs/theory_fem.md; the
  fault above came with an error of 0.28)."""
import sys, os, glob
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

case_file = case("notch_under_striker/notch_under_striker.prm")
root_y, width = 0.008 - 0.002, 0.001

old = run(case_file, "mode=fem", "fem/elements across v notch=0", "run/end time=0.00005",
          name="two_columns", expect=3)
s = summary(old)
print("two columns:", s["status"], "-", s["message"])
check(s["status"] == "numerical fault", f"status '{s['status']}' is a numerical fault")
msg = s["message"]
check("in the element at x = " in msg, "the fault message names the element")
x, y = [float(v) for v in msg.split("in the element at x = ")[1].split(" at step")[0].split()]
check(abs(x) <= 0.5 * width and abs(y - root_y) <= 0.002,
      f"the element ({x*1e3:.2f}, {y*1e3:.2f}) mm lies at the notch root "
      f"(|x| <= {0.5*width*1e3:.1f} mm, within 2 mm of y = {root_y*1e3:.0f} mm)")
states = sorted(glob.glob(os.path.join(old, "steps", "step-*.vtm")))
check(len(states) >= 2, f"the last good state is in the series ({len(states)} states: "
      f"{', '.join(os.path.basename(p) for p in states)})")

new = run(case_file, "mode=fem", "run/end time=0.0001", "run/output interval=0.0001",
          name="four_columns")
s = summary(new)
h = history(new)
print("four columns:", s["status"], "deflection", s["final_midspan_deflection"],
      "balance", s["energy"]["balance_error"], "steps", s["steps"])
check(s["status"] == "completed", f"the run completes ({s['status']})")
check(max(abs(e) for e in h["balance_error"]) < 1e-3,
      f"energy balance error below 1e-3 all the way "
      f"(largest {max(abs(e) for e in h['balance_error']):.2e})")
finish()
