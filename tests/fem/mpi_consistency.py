"""FEM-only run on 1 and 2 MPI ranks gives the same midspan deflection
history (issue 4: 1e-10 relative). The two runs partition the mesh
differently, so only the order of the sums at shared nodes differs."""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

sets = ["run/end time=0.001", "output/history interval=2e-5"]
one = history(run(case("fem_clamped_beam/clamped_beam.prm"), *sets, name="np1"))
two = history(run(case("fem_clamped_beam/clamped_beam.prm"), *sets, name="np2", mpi=2))
check(len(one["time"]) == len(two["time"]), f"same number of history rows ({len(one['time'])})")
check(one["step"] == two["step"], "history rows at the same time steps")
scale = max(abs(x) for x in one["midspan_uy"])
diff = max(abs(a - b) for a, b in zip(one["midspan_uy"], two["midspan_uy"]))
check(diff <= 1e-10 * scale,
      f"midspan deflection, 1 vs 2 ranks: max difference {diff:.3e} m, relative "
      f"{diff/scale:.3e} (tolerance 1e-10)")
# The time step follows the current element lengths, whose last bits depend
# on the order of the nodal sums (the partition); history.csv prints 12
# significant digits, so the times may differ by one unit in the last digit.
# Same tolerance as the deflection (issue 4: 1e-10 relative).
dt = max(abs(a - b) for a, b in zip(one["time"], two["time"]))
check(dt <= 1e-10 * one["time"][-1], f"same times (max difference {dt:.2e} s, tolerance "
      f"{1e-10 * one['time'][-1]:.1e} s)")
finish()
