"""The Taylor impact test in 3D FE (cases/taylor_bar): a 42CrMo4 rod,
L0 = 32.4 mm, R0 = 3.2 mm, at 287 m/s onto a frictionless rigid wall,
Johnson-Cook strength (A = 806 MPa, B = 614 MPa, n = 0.168, C = 0.0089,
m = 1.1, reference rate 1/s, T0 = 293.15 K, Tm = 1813.15 K), adiabatic
heating (c_p = 460 J/(kg K), Taylor-Quinney 0.9), E = 206.9 GPa, nu = 0.3,
rho = 7830 kg/m^3, 80 us. Reference: the Abaqus/Explicit 3D results quoted
with the DynELA 4.0 documentation's impact samples: final length 26.55 mm,
impact-face diameter 11.22 mm, peak plastic strain 1.84 (axisymmetric:
26.56 mm, 11.16 mm, 1.81; DynELA itself 26.52 mm, 11.15 mm).
Accepted (Q2, 4 cells across the radius, curved cells on the hull): final
length within 1%, impact-face diameter within 3%, the largest cell-average
plastic strain (what a one-point element reports) within 10% of the
Abaqus 3D figures; the initial kinetic energy within 0.5% of that of the
round rod, rho pi R0^2 L0 v^2 / 2 (the mesh follows the hull); energy
balance error below 1%; the outline's far-end radius within 1% of R0."""
import math
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

folder = run(case("taylor_bar/taylor_bar.prm"))
s = summary(folder)
rod = s["rod"]
src = "Abaqus/Explicit 3D, DynELA 4.0 documentation"
close(rod["length"], 26.55e-3, 0.01, "final length [m]", src)
close(rod["impact_face_diameter"], 11.22e-3, 0.03, "impact-face diameter [m]", src)
close(rod["max_cell_plastic_strain"], 1.84, 0.10, "peak plastic strain (cell average)", src)
print(f"(peak at a quadrature point {rod['max_plastic_strain']:.3f}, "
      f"peak temperature {rod['max_temperature']:.0f} K)")
# The outline (summary.json rod/profile): the far end of the rod stays
# elastic, so its radius is R0 within 1%; the rim of the impact face is on
# the hull, so twice the profile's largest radius is the face diameter.
prof = rod["profile"]
close(prof[0][1], 3.2e-3, 0.01, "radius of the far end [m]", "R0 (elastic tail)")
close(2 * max(p[1] for p in prof), rod["impact_face_diameter"], 1e-9,
      "twice the profile's largest radius [m]", "the impact-face diameter")
h = history(folder)
ke0 = 0.5 * 7830 * math.pi * 3.2e-3 ** 2 * 32.4e-3 * 287 ** 2
close(h["input"][0], ke0, 0.005, "initial kinetic energy [J]", "rho pi R0^2 L0 v^2 / 2")
err = max(abs(e) for e in h["balance_error"])
check(err < 0.01, f"energy balance error {err:.2e} < 1%")
finish()
