#!/usr/bin/env python3
"""The final outline of the rod from a run's summary.json (`rod/profile`:
axial position and radius of the hull, level by level), against the rod at
the start, with the reference final length and impact-face radius
(Abaqus/Explicit 3D, README.md) marked.

    python3 cases/taylor_bar/plot_profile.py RUN_FOLDER [RUN_FOLDER ...] [--out profile.png]

Writes profile.png (and profile.pdf) beside the first run folder unless
--out says otherwise."""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

L0, R0 = 32.4, 3.2            # mm, the rod at the start
L_REF, D_REF = 26.55, 11.22   # mm, Abaqus/Explicit 3D

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("runs", nargs="+", help="run folders (with summary.json)")
ap.add_argument("--out", help="output PNG (a PDF is written beside it)")
a = ap.parse_args()

fig, ax = plt.subplots(figsize=(5, 7.5))
ax.plot([0, R0, R0, 0], [0, 0, L0, L0], color="0.7", ls="--", label="at the start")
for run in a.runs:
    s = json.load(open(os.path.join(run, "summary.json")))
    prof = s["rod"]["profile"]
    y = [p[0] * 1e3 for p in prof]
    r = [p[1] * 1e3 for p in prof]
    top = max(y)
    # measured from the impact face (the wall) down
    z = [top - v for v in y]
    label = f"{s['mode']}, L = {s['rod']['length'] * 1e3:.2f} mm, D = {s['rod']['impact_face_diameter'] * 1e3:.2f} mm"
    ax.plot(r, [L0 - v for v in z], lw=2, label=label)
ax.axhline(L0 - L_REF, color="k", lw=0.8, ls=":")
ax.plot([0.5 * D_REF], [L0], "k^", label=f"reference: L = {L_REF} mm, D = {D_REF} mm")
ax.annotate("reference final length", (0.2, L0 - L_REF), xytext=(0.2, L0 - L_REF - 1.5), fontsize=8)
ax.set_xlabel("radius [mm]")
ax.set_ylabel("axial position, impact face at the top [mm]")
ax.set_title("Taylor impact, 42CrMo4 at 287 m/s, 80 µs", fontsize=10)
ax.set_xlim(0, 7)
ax.set_ylim(0, L0 + 1)
ax.set_aspect("equal")
ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1))
out = a.out or os.path.join(a.runs[0], "profile.png")
fig.tight_layout()
fig.savefig(out, dpi=150)
fig.savefig(os.path.splitext(out)[0] + ".pdf")
print(f"wrote {out}")
