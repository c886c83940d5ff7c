"""The FE side in 3D (hexahedra, the breadth along z): an elastic cantilever
(L/H = 20, square section 10 x 10 mm, Q2, 2 elements through the thickness
and across the breadth), initial first-mode velocity. Reference:
Euler-Bernoulli, omega = (1.875/L)^2 sqrt(E H^2 / (12 rho)) (free lateral
contraction: E itself in 3D); period within 2% (as the 2D test
fem.cantilever), total energy within 0.5% of the input."""
import math
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

E, rho = 210e9, 7850.0
L, H = 0.2, 0.01
omega = (1.875 / L) ** 2 * math.sqrt(E * H * H / (12 * rho))
T_ref = 2 * math.pi / omega
folder = run(case("fem_cantilever/cantilever.prm"), "dimension=3",
             "fem/elements through thickness=2", f"run/end time={2.5 * T_ref:.6g}",
             "output/probes=0.1, 0.005, 0.005", name="cantilever")
h = history(folder)
ups = [x for x in upward_zero_crossings(h["time"], h["probe0_uy"]) if x > 0.25 * T_ref]
check(len(ups) >= 2, f"3D cantilever: {len(ups)} upward zero crossings of the tip (>= 2)")
if len(ups) >= 2:
    close(ups[1] - ups[0], T_ref, 0.02, "3D cantilever: first-mode period [s]",
          "Euler-Bernoulli, kL = 1.875")
err = max(abs(e) for e in h["balance_error"])
check(err < 0.005, f"3D cantilever: total energy within {err:.2e} of the input (< 0.5%)")
finish()
