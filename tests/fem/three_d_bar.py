"""The FE side in 3D (hexahedra, the breadth along z): an elastic bar of
square section (5 x 5 mm, 100 mm long), velocity step V0 = 1 m/s on one end,
probe on the axis 50 mm away. Reference: Skalak (1957, J. Appl. Mech. 24,
59-64; the long-wave solution of the Pochhammer-Chree equations for a step
on a bar): the front spreads as an Airy integral, v/V0 = 1/3 + int_0^xi
Ai(-s) ds, which is V0/3 at t = L/c0 (not V0/2: lateral inertia delays the
half-point, +2% here), c0 = sqrt(E/rho) = 5172 m/s; behind the front
sigma_xx = -rho c0 V0. Accepted: the V0/3 crossing within 2% of L/c0, the
stress plateau within 3% of rho c0 V0, energy balance error < 1% (as the 2D
test, fem.bar_wave)."""
import math
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

E, rho, V0, dist = 210e9, 7850.0, 1.0, 0.05
c0 = math.sqrt(E / rho)
folder = run(case("fem_bar_wave/bar_wave.prm"), "dimension=3", "geometry/breadth=0.005",
             "output/probes=0, 0.0025, 0.0025", name="bar")
h = history(folder)
t, vx, sxx = h["time"], h["probe0_vx"], h["probe0_sxx"]
t3 = crossing_time(t, vx, V0 / 3)
close(t3, dist / c0, 0.02, "3D bar: time the probe reaches V0/3 [s]", "L/c0, Skalak 1957")
t2 = crossing_time(t, vx, 0.5 * V0)
print(f"(V0/2 is reached at {t2 / (dist / c0):.4f} L/c0: the dispersed front)")
plateau = [s for tt, s in zip(t, sxx) if tt > t3 + 3e-6]
close(-sum(plateau) / len(plateau), rho * c0 * V0, 0.03, "3D bar: stress plateau |sigma_xx| [Pa]",
      "rho c0 V0, 1D wave theory")
err = max(abs(e) for tt, e in zip(t, h["balance_error"]) if tt > 0.1 * t[-1])
check(err < 0.01, f"3D bar: energy balance error {err:.2e} < 1% (t > 10% of the run)")
finish()
