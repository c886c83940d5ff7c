"""Slow (not run in CI): the clamped beam of PHYSICS.md §6 with an
elastic-perfectly plastic material, as issue 4 states the check. Reference:
the rigid-plastic band widened by 15% (see tests/fem/clamped_beam.py). This
check does not pass at present: the plane-stress continuum necks (W_f/H about
6 at 8 ms); cases/fem_clamped_beam/README.md explains why."""
import math
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

H = CLAMPED_BEAM["H"]
for V0 in [4.0, 8.0, 12.0]:
    lo, hi = clamped_beam_band(V0, **CLAMPED_BEAM)
    folder = run(case("fem_clamped_beam/clamped_beam.prm"), f"striker/velocity={V0}",
                 "material/hardening/hardening modulus B=0", "run/end time=0.01",
                 name=f"v{V0:g}")
    h = history(folder)
    t, w = h["time"], h["midspan_uy"]
    wf = sum(-x for tt, x in zip(t, w) if tt > 0.75 * t[-1]) / sum(1 for tt in t if tt > 0.75 * t[-1])
    check(0.85 * lo <= wf / H <= 1.15 * hi,
          f"V0 = {V0}: W_f/H = {wf/H:.3f} in [{0.85*lo:.2f}, {1.15*hi:.2f}]")
finish()
