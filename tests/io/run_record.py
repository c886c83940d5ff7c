"""What a run records about itself (docs/user_guide.md, "The run folder"):

1. summary.json "run" holds what defines the run, each field equal to the
   value the case file (or its --set) gives: mode, dimension, stress state,
   striker mass and velocity, notches, particle spacing, FE element
   (degree, quadrature, cells) and the hybrid far-field element, version;
   the cell and particle counts equal those of the run's first ParaView
   output (counted in its .vtu/.vtp files, not taken from the summary);
2. the last screen line names the failure mode and the broken springs
   and eroded cells, as summary.json has them;
3. history.h5 carries the file attributes case, mode, version and the
   column names and units (equal to history.csv's header), and stores the
   counters step, eroded_cells, broken_springs and fragments as integers.
"""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *  # noqa: E402,F403
import h5py  # noqa: E402


def prm_values(case_file):
    """Every 'set' of a .prm file as {"section/sub/entry": "value"}."""
    values, sections = {}, []
    with open(case_file) as f:
        for line in f:
            text = line.split("#")[0].strip()
            if text.startswith("subsection "):
                sections.append(text[len("subsection "):].strip())
            elif text == "end":
                sections.pop()
            elif text.startswith("set ") and "=" in text:
                key, value = text[4:].split("=", 1)
                values["/".join(sections + [key.strip()])] = value.strip()
    return values


def count_in(file, what):
    """NumberOfCells / NumberOfPoints summed over the pieces of a VTK XML file."""
    with open(file) as f:
        return sum(int(n) for n in re.findall(what + r'="(\d+)"', f.read()))


def screen_run(case_file, name, *sets):
    """Run without --quiet; return (run folder, screen lines)."""
    out = os.path.join(SCRATCH, name)
    cmd = [HYBEAM, case_file, "--output", out, "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    check(p.returncode == 0, f"{name}: run exits 0 (got {p.returncode}: {p.stderr[-500:]})")
    return os.path.join(out, run_folder_name(case_file, sets)), p.stdout.strip().splitlines()


version = subprocess.run([HYBEAM, "--version"], capture_output=True, text=True).stdout.split()[1]

# Hybrid: the default case, shortened, with one-point Q1 far-field elements.
HYBRID = case("notched_beam/notched_beam.prm")
sets = ["run/end time=2e-5", "fem/degree=1", "fem/quadrature=reduced"]
folder, lines = screen_run(HYBRID, "hybrid", *sets)
c = prm_values(HYBRID)
s = summary(folder)
r = s.get("run", {})
print("summary.json run:", r)
check(r.get("mode") == c["mode"] == "hybrid" and r.get("dimension") == int(c["dimension"]) and
      r.get("stress_state") == c["stress state"],
      f"mode {r.get('mode')}, dimension {r.get('dimension')}, stress state "
      f"{r.get('stress_state')!r} as the case file sets them")
check(r.get("case") == HYBRID, f"case {r.get('case')!r} is the case file")
st = r.get("striker") or {}
check(st.get("mass") == float(c["striker/mass"]) and st.get("velocity") == float(c["striker/velocity"]),
      f"striker mass {st.get('mass')} kg, velocity {st.get('velocity')} m/s = the case's "
      f"{c['striker/mass']} kg, {c['striker/velocity']} m/s")
notches = r.get("notches") or [{}]
n = notches[0]
check(len(notches) == 1 and n.get("shape") == c["geometry/notch/shape"] and
      n.get("face") == c["geometry/notch/face"] and
      all(n.get(k) == float(c["geometry/notch/" + k]) for k in ("position", "depth", "width")),
      f"the notch {n} is the case's (shape, face, position, depth, width)")
check(r.get("particle_spacing") == float(c["sph/particle spacing"]),
      f"particle spacing {r.get('particle_spacing')} m = the case's {c['sph/particle spacing']} m")
fe = r.get("fe") or {}
check(fe.get("degree") == 1 and fe.get("quadrature") == "reduced" and
      fe.get("element") == "Q1 one-point (hourglass control)" and
      fe.get("elements_through_thickness") == int(c["fem/elements through thickness"]),
      f"FE element {fe.get('element')!r}, degree {fe.get('degree')}, quadrature "
      f"{fe.get('quadrature')} as --set gives them, {fe.get('elements_through_thickness')} through "
      "the thickness as the case")
check((r.get("hybrid") or {}).get("far_field_element") == "Q1 one-point (hourglass control)",
      f"hybrid far-field element {(r.get('hybrid') or {}).get('far_field_element')!r}")
first = os.path.join(folder, "steps", "step-000000")
cells = sum(count_in(os.path.join(first, f), "NumberOfCells") for f in os.listdir(first)
            if f.startswith("fem_"))
particles = count_in(os.path.join(first, "sph.vtp"), "NumberOfPoints")
check(fe.get("cells") == cells, f"FE cells {fe.get('cells')} = {cells} in the first output's .vtu")
check((r.get("sph") or {}).get("particles") == particles,
      f"particles {(r.get('sph') or {}).get('particles')} = {particles} in the first output's sph.vtp")
check(r.get("version") == version, f"version {r.get('version')} = hybeam --version's {version}")
want = (f"result: {s['failure_mode']}{', perforation' if s['perforation'] else ''}, "
        f"{s['broken_springs']} broken spring{'s' if s['broken_springs'] != 1 else ''}, "
        f"{s['eroded_cells']} eroded cell{'s' if s['eroded_cells'] != 1 else ''}")
check(lines and lines[-1] == want, f"hybrid: the last screen line {lines[-1:]} is {want!r}")
check(any(l.startswith("done: ") for l in lines), "hybrid: a 'done: ' line precedes it")

# FEM-only, the small notched beam of the study tests run to its end: it
# cracks at the notch (tests/studies/small_notched_beam.prm).
SMALL = os.path.join(SRC, "tests", "studies", "small_notched_beam.prm")
folder, lines = screen_run(SMALL, "fem")
s = summary(folder)
c = prm_values(SMALL)
r = s.get("run", {})
check(r.get("sph") is None and r.get("hybrid") is None and r.get("particle_spacing") is None,
      "fem: no SPH or hybrid entries in run")
check((r.get("striker") or {}).get("velocity") == float(c["striker/velocity"]) and
      (r.get("fe") or {}).get("degree") == int(c["fem/degree"]) and
      (r.get("fe") or {}).get("quadrature") == "full",
      f"fem: striker velocity, degree, quadrature as the case sets them: {r}")
want = (f"result: {s['failure_mode']}{', perforation' if s['perforation'] else ''}, "
        f"{s['eroded_cells']} eroded cell{'s' if s['eroded_cells'] != 1 else ''}")
check(lines and lines[-1] == want, f"fem: the last screen line {lines[-1:]} is {want!r}")
print(f"fem: {s['eroded_cells']} eroded cells, failure mode {s['failure_mode']!r}")

# history.h5 of that run.
with h5py.File(os.path.join(folder, "history.h5"), "r") as f:
    def attr(name):
        v = f.attrs.get(name)
        return v.decode() if isinstance(v, bytes) else v
    check(attr("case") == SMALL and attr("mode") == "fem" and attr("version") == version,
          f"history.h5 attributes case {attr('case')!r}, mode {attr('mode')!r}, version "
          f"{attr('version')!r}")
    with open(os.path.join(folder, "history.csv")) as h:
        header = h.readline().strip().split(",")
    names = [x.split(" [")[0] for x in header]
    units = [x.split(" [")[1][:-1] if " [" in x else "1" for x in header]
    as_list = lambda key: [x.decode() if isinstance(x, bytes) else str(x) for x in f.attrs[key]]
    check(as_list("columns") == names and as_list("units") == units,
          f"history.h5 'columns' and 'units' attributes equal history.csv's header ({len(names)} "
          "columns)")
    ints = {k for k in f.keys() if f[k].dtype.kind == "i"}
    check(ints == {"step", "eroded_cells", "broken_springs", "fragments"},
          f"integer datasets {sorted(ints)} are the counters step, eroded_cells, broken_springs, "
          "fragments (the rest floating point)")
    cols = history(folder)
    check(f["eroded_cells"][-1] == s["eroded_cells"] and list(f["step"][:]) == cols["step"],
          f"the counters equal history.csv and summary.json (last eroded_cells "
          f"{f['eroded_cells'][-1]})")
finish()
