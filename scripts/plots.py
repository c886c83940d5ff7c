#!/usr/bin/python3
"""Plots of the HyBeam study commands, each written as a PNG and, with the
same stem, a PDF.

Run with Debian's /usr/bin/python3 (python3-matplotlib, Agg backend); the
hybeam study commands call it, and it can be rerun by hand:

  plots.py ballistic-limit TABLE.csv RESULT.json OUT.png
  plots.py sweep sweep.csv OUT_DIR --params p1,p2 --quantity critical_velocity|final_midspan_deflection
  plots.py compare OUT_DIR mode=RUN_FOLDER [mode=RUN_FOLDER ...]

Axes are labelled in words with units (lengths in mm, times in ms, forces in
kN: ENTRIES and UNITS below), legends give values with units, titles name
the case (from the study folder, CASE-sweep and so on) and the striker
velocity, and every curve has its own line style and marker, so that
coincident curves (an SPH and a hybrid history that agree) stay visible.
Prints "wrote FILE" per file. Exit code 3 when matplotlib is missing (the
command then says plots were skipped), 2 for bad arguments.
"""
import csv
import glob
import json
import math
import os
import re
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    print(f"hybeam: plots: matplotlib is not available ({e}); install python3-matplotlib")
    sys.exit(3)

# Case entries as words, with the SI unit of the entry. Entries not listed
# are named by their last two path components (the entry alone in
# geometry), with the unit their documentation in a run's
# used_parameters.prm gives.
ENTRIES = {
    "geometry/notch/depth": ("notch depth", "m"),
    "geometry/notch/width": ("notch width", "m"),
    "geometry/notch/position": ("notch position", "m"),
    "geometry/span": ("span", "m"),
    "geometry/thickness": ("beam thickness", "m"),
    "geometry/breadth": ("beam breadth", "m"),
    "geometry/clamp length": ("clamp length", "m"),
    "striker/velocity": ("striker velocity", "m/s"),
    "striker/mass": ("striker mass", "kg"),
    "striker/radius": ("striker nose radius", "m"),
    "striker/width": ("striker nose width", "m"),
    "striker/position": ("striker position", "m"),
    "sph/particle spacing": ("particle spacing", "m"),
    "fem/degree": ("FE degree", ""),
    "fem/elements through thickness": ("elements through the thickness", ""),
    "run/end time": ("end time", "s"),
    "mode": ("mode", ""),
}
# SI unit -> (unit shown, factor from SI).
UNITS = {"m": ("mm", 1e3), "s": ("ms", 1e3), "N": ("kN", 1e-3), "Pa": ("MPa", 1e-6),
         "m/s": ("m/s", 1.0), "kg": ("kg", 1.0), "J": ("J", 1.0), "": ("", 1.0)}
# Fixed curve styles, drawn in this order: the first curve wide and solid
# underneath, the later ones narrower with their own dashes and markers on
# top, so that curves that coincide all show.
STYLES = [dict(color="tab:blue", linestyle="-", marker="o", linewidth=2.6),
          dict(color="tab:orange", linestyle=(0, (6, 3)), marker="s", linewidth=1.8),
          dict(color="tab:green", linestyle=(0, (1.5, 2)), marker="^", linewidth=1.8),
          dict(color="tab:red", linestyle=(0, (8, 3, 2, 3)), marker="D", linewidth=1.5),
          dict(color="tab:purple", linestyle=(0, (3, 2)), marker="v", linewidth=1.5),
          dict(color="tab:brown", linestyle=(0, (10, 2, 2, 2, 2, 2)), marker="P", linewidth=1.5)]
MODE_ORDER = ["fem", "sph", "hybrid"]
STUDY_SUFFIXES = ("-sweep", "-compare", "-ballistic-limit")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        x = float(text)
        return x if math.isfinite(x) else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def read_prm(path):
    """A run's used_parameters.prm as 'section/entry' -> (value text, unit
    from the entry's documentation '[unit]' or '')."""
    values, stack, doc = {}, [], ""
    try:
        with open(path) as f:
            for line in f:
                text = line.strip()
                if text.startswith("#"):
                    doc += " " + text[1:].strip()
                    continue
                text = text.split("#", 1)[0].strip()
                if text.startswith("subsection "):
                    stack.append(text[len("subsection "):].strip())
                elif text == "end" and stack:
                    stack.pop()
                elif text.startswith("set ") and "=" in text:
                    key, value = text[4:].split("=", 1)
                    doc = doc.rstrip()
                    unit = doc[doc.rfind("[") + 1:-1] if doc.endswith("]") else ""
                    values["/".join(stack + [key.strip()])] = (value.strip(), unit)
                doc = ""
    except OSError:
        pass
    return values


def entry(path, prm=None):
    """(label, shown unit, factor from SI) of a case entry path."""
    if path in ENTRIES:
        label, si = ENTRIES[path]
    else:
        parts = path.split("/")[-2:]
        label = " ".join(parts[1:] if parts[0] == "geometry" else parts)
        si = (prm or {}).get(path, ("", ""))[1]
    shown, factor = UNITS.get(si, (si, 1.0))
    return label, shown, factor


def axis_label(label, unit):
    return f"{label} [{unit}]" if unit else label


def value_text(path, text, prm=None):
    """'notch width = 1 mm' for an entry and its value in SI units."""
    label, unit, factor = entry(path, prm)
    x = number(text)
    value = f"{x * factor:.4g}" if math.isfinite(x) else text
    return f"{label} = {value}" + (f" {unit}" if unit else "")


def safe(text):
    """A name as the study commands make folder names of it."""
    return "".join(c if c.isalnum() or c in ".+-" else "_" for c in text)


def point_text(name, prm):
    """A sweep point's folder name (depth=0.001_width=0.002) in words: each
    column is the entry of prm (a run of the point) with that name (or
    path) and value."""
    pieces = re.sub(r"_p\d+$", "", name).split("=")
    keys, values = [pieces[0]], []
    for mid in pieces[1:-1]:
        value, _, key = mid.partition("_")
        values.append(value)
        keys.append(key)
    values.append(pieces[-1])
    words = []
    for key, value in zip(keys, values):
        paths = [p for p, (v, _) in prm.items()
                 if key in (safe(p), safe(p.split("/")[-1])) and
                 (safe(v) == value or number(v) == number(value))]
        words.append(value_text(paths[0], value, prm) if len(paths) == 1 else f"{key} = {value}")
    return ", ".join(words)


def case_name(folder):
    """The case of a study folder CASE-sweep, CASE-compare or
    CASE-ballistic-limit; for a search of a sweep point 'CASE, POINT'."""
    folder = os.path.abspath(folder)
    base, parent = os.path.basename(folder), os.path.basename(os.path.dirname(folder))
    for suffix in STUDY_SUFFIXES:
        if base.endswith(suffix):
            return base[: -len(suffix)]
    for suffix in STUDY_SUFFIXES:
        if parent.endswith(suffix):
            return f"{parent[: -len(suffix)]}, {point_text(base, find_prm(folder))}"
    return base


def find_prm(folder):
    """used_parameters.prm of a run in folder or below it (the first found)."""
    direct = os.path.join(folder, "used_parameters.prm")
    if os.path.exists(direct):
        return read_prm(direct)
    found = sorted(glob.glob(os.path.join(folder, "**", "used_parameters.prm"), recursive=True))
    return read_prm(found[0]) if found else {}


def velocity_text(prms):
    """'striker 30 m/s' from runs' parameters (all the velocities found)."""
    vs = sorted({number(p["striker/velocity"][0]) for p in prms if "striker/velocity" in p})
    vs = [v for v in vs if math.isfinite(v)]
    return f"striker {', '.join(f'{v:g}' for v in vs)} m/s" if vs else ""


def style(k, n_points):
    """Line style k (fixed order) with markers spaced so that about 12 show,
    shifted per curve so that markers of coincident curves do not cover one
    another."""
    s = dict(STYLES[k % len(STYLES)])
    step = max(1, n_points // 12)
    s["markevery"] = ((k * step // 3) % step, step)
    s["markersize"] = 8 if k == 0 else 6
    s["markerfacecolor"] = "none" if k else s["color"]
    s["zorder"] = 2 + k
    return s


def set_title(ax, heading, what):
    """'heading: what' on one line, or on two where it is long."""
    text = f"{heading}: {what}" if heading else what
    ax.set_title(text if len(text) <= 64 else f"{heading}\n{what}", fontsize=11)


def save(fig, path):
    """path (.png) and the same stem as .pdf."""
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    pdf = os.path.splitext(path)[0] + ".pdf"
    fig.savefig(pdf)
    plt.close(fig)
    print(f"wrote {path}")
    print(f"wrote {pdf}")


def ballistic_limit(table, result_file, out):
    rows = read_csv(table)
    with open(result_file) as f:
        result = json.load(f)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    # y: the crack length through the ligament when known, else the final
    # midspan deflection.
    use_crack = any(math.isfinite(number(r["crack_length [m]"])) for r in rows)
    ykey, ylabel = (("crack_length [m]", "crack length through the ligament [mm]") if use_crack
                    else ("final_midspan_deflection [m]", "final midspan deflection [mm]"))
    styles = {"holds": ("o", "tab:blue", "holds"),
              "fails": ("s", "tab:red", f"fails ({result['criterion']})"),
              "unfinished": ("d", "tab:gray", "impact not finished by --max-end-time"),
              "error": ("x", "black", "run did not complete")}
    for outcome, (marker, colour, label) in styles.items():
        pts = [(number(r["velocity [m/s]"]), number(r[ykey])) for r in rows if r["outcome"] == outcome]
        if pts:
            ax.plot([p[0] for p in pts], [1e3 * p[1] if math.isfinite(p[1]) else 0.0 for p in pts],
                    marker, color=colour, label=label, markersize=7, linestyle="none")
    lo, hi = result.get("v_low"), result.get("v_high")
    if lo is not None and hi is not None:
        ax.axvspan(lo, hi, color="tab:orange", alpha=0.25, label=f"bracket {lo:g} to {hi:g} m/s")
    if result.get("critical_velocity") is not None:
        ax.axvline(result["critical_velocity"], color="tab:orange", linestyle="--",
                   label=f"critical velocity {result['critical_velocity']:g} m/s")
    ax.set_xlabel("striker velocity [m/s]")
    ax.set_ylabel(ylabel)
    set_title(ax, case_name(os.path.dirname(os.path.abspath(out))),
              f"ballistic limit ({result['state']})")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    save(fig, out)
    return fig


def no_bracket(ax, rows, p, numeric, factor, out_dir, color, labelled):
    """Points whose search found no bracket have no critical velocity: a
    triangle at --max pointing up (holds there: critical > max) or at --min
    pointing down (fails there: critical < min), from the point's
    ballistic_limit.json, in the colour of the point's curve. @p labelled:
    the marks already in the legend (one entry each)."""
    marks = {"no bracket: holds at --max": ("max", "^", "holds at --max (critical velocity above)"),
             "no bracket: fails at --min": ("min", "v", "fails at --min (critical velocity below)")}
    for r in rows:
        if r.get("state") not in marks:
            continue
        key, marker, label = marks[r["state"]]
        try:
            with open(os.path.join(out_dir, r["point"], "ballistic_limit.json")) as f:
                v = float(json.load(f)[key])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        x = factor * number(r[p]) if numeric else r[p]
        ax.plot([x], [v], marker, color=color, markersize=9, linestyle="none",
                markeredgecolor="black", label=None if key in labelled else label)
        labelled.add(key)


def sweep(table, out_dir, params, quantity):
    """One plot per swept entry: the quantity against the entry, one curve
    per combination of the other entries. Returns the figures."""
    rows = read_csv(table)
    prm = find_prm(out_dir)
    if quantity == "critical_velocity":
        qkey, qlabel, scale = "critical_velocity [m/s]", "critical striker velocity [m/s]", 1.0
    else:
        qkey, qlabel, scale = "final_midspan_deflection [m]", "final midspan deflection [mm]", 1e3
    velocity = ""
    if quantity != "critical_velocity" and "striker/velocity" not in params:
        velocity = velocity_text([read_prm(os.path.join(r["folder"], "used_parameters.prm"))
                                  for r in rows if r.get("folder")] or [prm])
    figures = []
    for p in params:
        label, unit, factor = entry(p, prm)
        others = [q for q in params if q != p]
        groups = {}
        for r in rows:
            key = ", ".join(value_text(q, r[q], prm) for q in others) or qlabel.split(" [")[0]
            groups.setdefault(key, []).append(r)
        numeric = all(math.isfinite(number(r[p])) for r in rows)
        fig, ax = plt.subplots(figsize=(7, 4.2))
        labelled = set()
        bracket_label = "bracket of the search"
        for k, (key, rs) in enumerate(groups.items()):
            xs = [factor * number(r[p]) if numeric else r[p] for r in rs]
            ys = [scale * number(r[qkey]) for r in rs]
            if numeric:
                order = sorted(range(len(xs)), key=lambda i: xs[i])
                xs, ys = [xs[i] for i in order], [ys[i] for i in order]
            st = style(k, len(xs))
            st["markevery"] = None
            line, = ax.plot(xs, ys, label=key, **st)
            if quantity == "critical_velocity":
                # The bracket of each search as an error bar.
                for r in rs:
                    lo, hi = number(r.get("v_low [m/s]")), number(r.get("v_high [m/s]"))
                    if math.isfinite(lo) and math.isfinite(hi):
                        x = factor * number(r[p]) if numeric else r[p]
                        ax.plot([x, x], [lo, hi], "-", color=line.get_color(), alpha=0.4,
                                linewidth=5, label=bracket_label)
                        bracket_label = None
                no_bracket(ax, rs, p, numeric, factor, out_dir, line.get_color(), labelled)
        ax.set_xlabel(axis_label(label, unit))
        ax.set_ylabel(qlabel)
        set_title(ax, ", ".join(x for x in (case_name(out_dir), velocity) if x),
                  f"{qlabel.split(' [')[0]} against {label}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        name = p.split("/")[-1]
        save(fig, os.path.join(out_dir, f"sweep_{name.replace(' ', '_')}.png"))
        figures.append(fig)
    return figures


def history(folder):
    with open(os.path.join(folder, "history.csv"), newline="") as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    cols = {n: [] for n in names}
    for r in rows[1:]:
        for n, v in zip(names, r):
            cols[n].append(number(v))
    return cols


def compare(out_dir, runs):
    """The modes' histories on common axes; returns the figures."""
    data, prms = {}, []
    for item in runs:
        mode, folder = item.split("=", 1)
        try:
            data[mode] = history(folder)
            prms.append(read_prm(os.path.join(folder, "used_parameters.prm")))
        except (OSError, IndexError) as e:
            print(f"no history for {mode}: {e}")
    if not data:
        print("hybeam: plots: no run has a history.csv")
        sys.exit(1)
    modes = sorted(data, key=lambda m: (MODE_ORDER.index(m) if m in MODE_ORDER else len(MODE_ORDER), m))
    heading = ", ".join(x for x in (case_name(out_dir), velocity_text(prms)) if x)
    figures = []

    def curves(ax, column, scale, xlabel=True):
        for k, mode in enumerate(modes):
            h = data[mode]
            if column in h:
                ax.plot([1e3 * t for t in h["time"]], [scale * v for v in h[column]], label=mode,
                        **style(k, len(h["time"])))
        if xlabel:
            ax.set_xlabel("time [ms]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)

    for column, ylabel, scale, file, what in [
            ("midspan_uy", "midspan deflection -u_y [mm]", -1e3, "compare_deflection.png",
             "midspan deflection"),
            ("striker_vy", "striker velocity v_y [m/s]", 1.0, "compare_striker_velocity.png",
             "striker velocity"),
            ("contact_force_y", "contact force on the striker F_y [kN]", 1e-3,
             "compare_contact_force.png", "contact force")]:
        fig, ax = plt.subplots(figsize=(7, 4.2))
        curves(ax, column, scale)
        ax.set_ylabel(ylabel)
        set_title(ax, heading, what)
        save(fig, os.path.join(out_dir, file))
        figures.append(fig)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for k, (ax, (column, title)) in enumerate(zip(axes.flat, [
            ("kinetic", "kinetic energy of the beam"), ("internal", "internal energy"),
            ("plastic", "plastic work"), ("striker_kinetic", "striker kinetic energy")])):
        curves(ax, column, 1.0, xlabel=k >= 2)
        ax.set_title(title)
        ax.set_ylabel("energy [J]")
    fig.suptitle(f"{heading}: energies")
    save(fig, os.path.join(out_dir, "compare_energies.png"))
    figures.append(fig)
    return figures


def main(argv):
    if len(argv) >= 4 and argv[0] == "ballistic-limit":
        ballistic_limit(argv[1], argv[2], argv[3])
    elif len(argv) >= 3 and argv[0] == "sweep":
        args = argv[3:]
        params = args[args.index("--params") + 1].split(",") if "--params" in args else []
        quantity = args[args.index("--quantity") + 1] if "--quantity" in args else "final_midspan_deflection"
        sweep(argv[1], argv[2], params, quantity)
    elif len(argv) >= 3 and argv[0] == "compare":
        compare(argv[1], argv[2:])
    else:
        print("hybeam: plots: usage: " + __doc__.split("\n\n")[1].strip())
        sys.exit(2)


if __name__ == "__main__":
    main(sys.argv[1:])
