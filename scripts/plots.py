#!/usr/bin/python3
"""Plots of the HyBeam study commands (issue 7), written as PNG files.

Run with Debian's /usr/bin/python3 (python3-matplotlib, Agg backend); the
hybeam study commands call it, and it can be rerun by hand:

  plots.py ballistic-limit TABLE.csv RESULT.json OUT.png
  plots.py sweep sweep.csv OUT_DIR --params p1,p2 --quantity critical_velocity|final_midspan_deflection
  plots.py compare OUT_DIR mode=RUN_FOLDER [mode=RUN_FOLDER ...]

Every plot has axes with units and a legend. Prints "wrote FILE" per file.
Exit code 3 when matplotlib is missing (the command then says plots were
skipped), 2 for bad arguments.
"""
import csv
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    print(f"hybeam: plots: matplotlib is not available ({e}); install python3-matplotlib")
    sys.exit(3)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        x = float(text)
        return x if math.isfinite(x) else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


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
              "error": ("x", "black", "run did not complete")}
    for outcome, (marker, colour, label) in styles.items():
        pts = [(number(r["velocity [m/s]"]), number(r[ykey])) for r in rows if r["outcome"] == outcome]
        if pts:
            ax.plot([p[0] for p in pts], [1e3 * p[1] if math.isfinite(p[1]) else 0.0 for p in pts],
                    marker, color=colour, label=label, markersize=7, linestyle="none")
    lo, hi = result.get("v_low"), result.get("v_high")
    if lo is not None and hi is not None:
        ax.axvspan(lo, hi, color="tab:orange", alpha=0.25, label=f"bracket [{lo:g}, {hi:g}] m/s")
    if result.get("critical_velocity") is not None:
        ax.axvline(result["critical_velocity"], color="tab:orange", linestyle="--",
                   label=f"critical estimate {result['critical_velocity']:g} m/s")
    ax.set_xlabel("striker velocity [m/s]")
    ax.set_ylabel(ylabel)
    ax.set_title(f"ballistic-limit search: {result['state']}")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    save(fig, out)


def no_bracket(ax, rows, p, numeric, out_dir, color, labelled):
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
        x = number(r[p]) if numeric else r[p]
        ax.plot([x], [v], marker, color=color, markersize=9, linestyle="none",
                markeredgecolor="black", label=None if key in labelled else label)
        labelled.add(key)


def sweep(table, out_dir, params, quantity):
    rows = read_csv(table)
    if quantity == "critical_velocity":
        qkey, qlabel, scale = "critical_velocity [m/s]", "critical striker velocity [m/s]", 1.0
    else:
        qkey, qlabel, scale = "final_midspan_deflection [m]", "final midspan deflection [mm]", 1e3
    for p in params:
        others = [q for q in params if q != p]
        groups = {}
        for r in rows:
            label = ", ".join(f"{q.split('/')[-1]} = {r[q]}" for q in others) or "all points"
            groups.setdefault(label, []).append(r)
        numeric = all(math.isfinite(number(r[p])) for r in rows)
        fig, ax = plt.subplots(figsize=(7, 4.2))
        labelled = set()
        for label, rs in groups.items():
            xs = [number(r[p]) if numeric else r[p] for r in rs]
            ys = [scale * number(r[qkey]) for r in rs]
            if numeric:
                order = sorted(range(len(xs)), key=lambda i: xs[i])
                xs, ys = [xs[i] for i in order], [ys[i] for i in order]
            line, = ax.plot(xs, ys, "o-", label=label)
            if quantity == "critical_velocity":
                # The bracket of each search as an error bar.
                for r in rs:
                    lo, hi = number(r.get("v_low [m/s]")), number(r.get("v_high [m/s]"))
                    if math.isfinite(lo) and math.isfinite(hi):
                        x = number(r[p]) if numeric else r[p]
                        ax.plot([x, x], [lo, hi], "-", color=line.get_color(), alpha=0.5,
                                linewidth=4)
                no_bracket(ax, rs, p, numeric, out_dir, line.get_color(), labelled)
        name = p.split("/")[-1]
        unit = "[m]" if name in ("depth", "width", "position", "thickness", "span", "radius") else ""
        if name == "velocity":
            unit = "[m/s]"
        if name == "mass":
            unit = "[kg]"
        ax.set_xlabel(f"{p} {unit}".strip())
        ax.set_ylabel(qlabel)
        ax.set_title(f"sweep of {name}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        save(fig, os.path.join(out_dir, f"sweep_{name.replace(' ', '_')}.png"))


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
    data = {}
    for item in runs:
        mode, folder = item.split("=", 1)
        try:
            data[mode] = history(folder)
        except (OSError, IndexError) as e:
            print(f"no history for {mode}: {e}")
    if not data:
        print("hybeam: plots: no run has a history.csv")
        sys.exit(1)

    def one(column, ylabel, scale, file, title):
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for mode, h in data.items():
            if column in h:
                ax.plot([1e3 * t for t in h["time"]], [scale * v for v in h[column]], label=mode)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        save(fig, os.path.join(out_dir, file))

    one("midspan_uy", "midspan deflection -u_y [mm]", -1e3, "compare_deflection.png",
        "midspan deflection")
    one("striker_vy", "striker velocity v_y [m/s]", 1.0, "compare_striker_velocity.png",
        "striker velocity")
    one("contact_force_y", "contact force on the striker F_y [kN]", 1e-3,
        "compare_contact_force.png", "contact force")
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, (column, title) in zip(axes.flat, [("kinetic", "kinetic energy of the beam"),
                                               ("internal", "internal energy"),
                                               ("plastic", "plastic work"),
                                               ("striker_kinetic", "striker kinetic energy")]):
        for mode, h in data.items():
            if column in h:
                ax.plot([1e3 * t for t in h["time"]], h[column], label=mode)
        ax.set_title(title)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("energy [J]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    save(fig, os.path.join(out_dir, "compare_energies.png"))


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
