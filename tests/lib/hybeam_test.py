"""Helpers for the script tests: run the hybeam command on a case and read
its results. A script test is run by ctest as
    python3 tests/<label>/<name>.py HYBEAM SOURCE_DIR SCRATCH_DIR
and passes when it exits 0. Each check prints what it measured, the
reference, the tolerance and where the reference comes from."""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

HYBEAM, SRC, SCRATCH = sys.argv[1], sys.argv[2], sys.argv[3]
_failures = []


def case(path):
    """Absolute path of a case file given relative to cases/."""
    return os.path.join(SRC, "cases", path)


def run(case_file, *sets, name=None, expect=0, mpi=0, timeout=1800, extra=()):
    """Run hybeam on case_file with --set overrides; return the run folder.
    expect: the exit code required, or None for any (the caller then reads
    the run's summary.json status)."""
    out = os.path.join(SCRATCH, name or "run")
    cmd = [HYBEAM, case_file, "--output", out, "--overwrite", "--quiet"]
    if mpi:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(mpi)] + cmd
    for s in sets:
        cmd += ["--set", s]
    cmd += list(extra)
    env = dict(os.environ, OMPI_MCA_rmaps_base_oversubscribe="1")
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if expect is not None and p.returncode != expect:
        print(" ".join(cmd))
        print(p.stdout[-3000:])
        print(stderr_tail(p.stderr))
        raise SystemExit(f"hybeam exited {p.returncode}, expected {expect}")
    return os.path.join(out, run_folder_name(case_file, sets))


def case_mode(case_file):
    """The mode a case file sets at its top level (fem, the default, if none)."""
    if case_file.endswith(".json"):
        with open(case_file) as f:
            return json.load(f).get("mode", "fem")
    depth, mode = 0, "fem"
    with open(case_file) as f:
        for line in f:
            words = line.split("#")[0].split()
            if not words:
                continue
            if words[0] == "subsection":
                depth += 1
            elif words[0] == "end":
                depth -= 1
            elif depth == 0 and words[:2] == ["set", "mode"] and "=" in line:
                mode = line.split("#")[0].split("=", 1)[1].strip()
    return mode


def run_folder_name(case_file, sets=()):
    """The run folder's name (docs/user_guide.md, "The run folder"): run/name
    if set, else the case file's name, followed by -<mode> when a --set
    mode=... gives another mode than the case file's."""
    name, mode = None, None
    for s in sets:
        key, _, value = s.partition("=")
        if key == "run/name" and value:
            name = value
        elif key == "mode":
            mode = value.strip()
    if name:
        return name
    stem = os.path.splitext(os.path.basename(case_file))[0]
    return stem if mode is None or mode == case_mode(case_file) else f"{stem}-{mode}"


def mode_runs(case_file, mode):
    """Whether this build runs case_file in `mode` (a run of 2 microseconds in
    SCRATCH/probe/<mode>; a build without SPH refuses sph and hybrid)."""
    p = subprocess.run([HYBEAM, case_file, "--output", os.path.join(SCRATCH, "probe"),
                        "--overwrite", "--quiet", "--set", f"mode={mode}",
                        "--set", "run/end time=2e-6", "--set", "run/output interval=1e-6",
                        "--set", f"run/name={mode}"],
                       capture_output=True, text=True, timeout=600)
    print(f"probe {mode}: exit {p.returncode} {p.stderr.strip()[-300:]}")
    return p.returncode == 0


def stderr_tail(text, n=3000):
    """The last n characters of a run's stderr; in the sanitized build
    (scripts/test-sanitize) all of a sanitizer report, which starts with the
    stack."""
    for marker in ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", ": runtime error: "):
        i = text.find(marker)
        if i >= 0:
            return text[text.rfind("\n", 0, i) + 1:]
    return text[-n:]


def history(folder):
    """history.csv as a dict of column name (without unit) -> list of floats."""
    with open(os.path.join(folder, "history.csv")) as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    cols = {n: [] for n in names}
    for r in rows[1:]:
        for n, v in zip(names, r):
            cols[n].append(float(v))
    return cols


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def check(ok, what):
    print(("PASS: " if ok else "FAIL: ") + what)
    if not ok:
        _failures.append(what)


def close(value, reference, rel_tol, what, source):
    err = abs(value - reference) / abs(reference)
    check(err <= rel_tol,
          f"{what}: {value:.6g} vs {reference:.6g} (rel. error {err:.3g}, tolerance "
          f"{rel_tol:g}; reference: {source})")
    return err


def check_energy_partition(s, what=""):
    """The energy partition of a run's summary.json adds up. The
    zones' plastic work plus fracture equals the plastic work of the energy
    report (two sums over the same points; 2e-9 relative: each of the
    numbers is printed to 10 significant digits, which alone allows 1e-9;
    1e-12 J absolute for a run without plastic work), and the partition's sum equals the
    input energy within the run's energy balance error (plus 1e-6 of the
    input: summary.json prints 10 significant digits)."""
    p, e = s["energy_partition"], s["energy"]
    zones = sum(p[k] for k in ("plastic_notch", "plastic_left_support", "plastic_right_support",
                               "plastic_under_striker", "plastic_elsewhere", "fracture"))
    check(abs(zones - e["plastic"]) <= 2e-9 * abs(e["plastic"]) + 1e-12,
          f"{what}plastic work by zone + fracture {zones:.10g} J = energy.plastic "
          f"{e['plastic']:.10g} J (2e-9 relative)")
    check(abs(p["sum"] - p["input"]) <= abs(p["balance_error"]) * p["input"] + 1e-6 * p["input"],
          f"{what}energy partition sum {p['sum']:.6g} J = input {p['input']:.6g} J within the "
          f"balance error {p['balance_error']:.3g}")


# The clamped beam of the verification checks (docs/user_guide.md; Jones 1989,
# Structural Impact; cases/fem_clamped_beam): sigma0 = 300 MPa,
# span 2L = 101.6 mm, breadth B = 10.16 mm, thickness H = 6 mm, striker 5 kg.
CLAMPED_BEAM = dict(sigma0=300e6, span=0.1016, B=0.01016, H=0.006, G=5.0)


def clamped_beam_band(V0, sigma0, span, B, H, G):
    """Rigid-plastic bounds on W_f/H for a mass G striking a clamped beam at
    midspan at V0, membrane forces included (Jones 1989, Structural Impact;
    docs/user_guide.md, "Verification checks"): 1/2[(1 + G V0^2 L/(2 M0 H))^1/2 - 1] with M0 = sigma0 B
    H^2/4 (circumscribing: the lower value) and 0.618 M0 (inscribing)."""
    L = span / 2
    M0 = sigma0 * B * H * H / 4
    f = lambda m0: 0.5 * (math.sqrt(1 + G * V0 ** 2 * L / (2 * m0 * H)) - 1)
    return f(M0), f(0.618 * M0)


def clamped_beam_final_deflection(h):
    """Permanent midspan deflection of a clamped-beam run: the mean over the
    last quarter of the run, after the striker has rebounded (the beam
    oscillates about it)."""
    t, w = h["time"], h["midspan_uy"]
    tail = [-x for tt, x in zip(t, w) if tt > 0.75 * t[-1]]
    return sum(tail) / len(tail)


def check_clamped_beam_run(h, wf, lo, hi, H):
    """The clamped-beam checks on a run with final deflection wf:
    W_f/H in the rigid-plastic band [lo, hi] widened by 15% each side, the
    striker rebounded, the energy shares stated (elastic fraction), and the
    energy balance error below 1% of the input."""
    check(0.85 * lo <= wf / H <= 1.15 * hi,
          f"final deflection W_f/H = {wf/H:.3f} in [{0.85*lo:.2f}, {1.15*hi:.2f}] "
          f"(rigid-plastic band {lo:.2f} .. {hi:.2f} widened by 15%)")
    check(h["striker_vy"][-1] > 0, "the striker has rebounded by the end of the run")
    Ein = h["input"][-1]
    print(f"at the end: elastic energy {h['elastic'][-1]/Ein*100:.2f}% of the input, "
          f"plastic {h['plastic'][-1]/Ein*100:.1f}%, striker kinetic "
          f"{h['striker_kinetic'][-1]/Ein*100:.2f}%, beam kinetic {h['kinetic'][-1]/Ein*100:.2f}%")
    err = max(abs(e) for e in h["balance_error"])
    check(err < 0.01, f"energy balance error {err:.2e} < 1% of the input energy")


def crossing_time(t, y, level):
    """First time at which y crosses level (linear interpolation)."""
    for i in range(1, len(t)):
        if (y[i - 1] - level) * (y[i] - level) <= 0 and y[i] != y[i - 1]:
            return t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1])
    return float("nan")


def upward_zero_crossings(t, y):
    out = []
    for i in range(1, len(t)):
        if y[i - 1] < 0 <= y[i]:
            out.append(t[i - 1] - y[i - 1] * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))
    return out


def finish():
    if _failures:
        print(f"{len(_failures)} check(s) failed")
        raise SystemExit(1)
    print("all checks passed")


# Start from an empty scratch folder: results of an earlier run of the same
# test must not be mistaken for this run's.
shutil.rmtree(SCRATCH, ignore_errors=True)
os.makedirs(SCRATCH, exist_ok=True)
