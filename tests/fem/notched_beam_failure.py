"""With damage and erosion on, a notched clamped beam struck hard enough
fails at the notch. Case: cases/fem_notched_beam (the representative beam
of docs/studies.md, mild steel, critical plastic strain 0.3, notch 2 mm deep and 1 mm wide at
midspan on the face opposite the striker), coarse: 4 Q2 elements through the
thickness, striker 1 kg at 25 m/s, 0.9 ms. Checks: elements erode, by
damage (not by inversion); all of them lie in the notch's ligament column
(|x| within half the notch width plus one element); the first one sits at
the notch root (the lowest eroded y); the crack crosses the whole ligament
(to within one element of the top face); the energy balance error stays
below 1% with the eroded energy booked. A flawless beam at the same speed
does not fail at midspan. (With the nonlocal damage of 1 mm the first
element erodes at 0.35 ms, with the local indicator at 0.24 ms: the
average over 1 mm is below the peak at the root.)"""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

H, depth, width = 0.008, 0.002, 0.001
element = H / 4
sets = ["fem/elements through thickness=4", "striker/velocity=25", "run/end time=0.0009",
        "run/output interval=0.0001"]
s = summary(run(case("fem_notched_beam/notched_beam.prm"), *sets, name="notched"))
print("notched:", s["eroded_cells"], "eroded cells, region", s["eroded_region"],
      "first at", s["first_eroded_cell"], "t =", s["first_erosion_time"])
check(s["eroded_cells"] > 0 and s["cells_eroded_by_damage"] == s["eroded_cells"],
      f"{s['eroded_cells']} elements eroded, {s['cells_eroded_by_damage']} of them by damage")
r = s["eroded_region"]
check(max(abs(r["x_min"]), abs(r["x_max"])) <= 0.5 * width + element,
      f"every eroded element lies at the notch: |x| <= {(0.5*width+element)*1e3:.2f} mm "
      f"(found {r['x_min']*1e3:.2f} .. {r['x_max']*1e3:.2f} mm)")
check(s["first_eroded_cell"][1] <= r["y_min"] + 1e-12 and r["y_min"] < depth + element,
      f"the first eroded element is at the notch root (y = {s['first_eroded_cell'][1]*1e3:.2f} mm, "
      f"root at {depth*1e3:.1f} mm)")
ligament = H - depth
check(r["y_max"] - depth >= ligament - element,
      f"the crack crosses the ligament ({(r['y_max']-depth)*1e3:.2f} of {ligament*1e3:.1f} mm, "
      f"to within one element {element*1e3:.1f} mm)")
check(abs(s["energy"]["balance_error"]) < 0.01,
      f"energy balance error {s['energy']['balance_error']:.2e} < 1% (eroded energy "
      f"{s['energy']['eroded']:.2f} J booked)")
f = summary(run(case("fem_notched_beam/notched_beam.prm"), *sets, "geometry/notch/shape=none",
                name="flawless"))
mid = [0] if f["eroded_cells"] == 0 else [f["eroded_region"]["x_min"], f["eroded_region"]["x_max"]]
check(f["eroded_cells"] == 0 or min(abs(x) for x in mid) > 0.01,
      f"the flawless beam does not fail at midspan ({f['eroded_cells']} eroded cells)")
finish()
