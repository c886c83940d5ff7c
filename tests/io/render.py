"""scripts/render.py makes a picture usable as it is (docs/paraview.md, "A
standard picture without the GUI"), checked on the pixels of the PNGs it
writes for a short hybrid run of cases/notched_beam that has broken springs
(the first springs break at about 0.25 ms; the run ends at 0.3 ms):

- the body fills the width: the fitted window is the body's x extent (from
  the run's own files) and the FE nodes, mapped to pixels with the camera
  the script prints, land on non-background pixels and span at least 90%
  of the width;
- between the title strip and the bar strip the frame away from the body is
  background (white) at at least 97% of the pixels;
- the crack shows: at at least 90% of the particles with broken springs the
  picture has the crack colour (near black), and at most 2% of the intact
  particles with low damage (< 0.5) away from the crack have it (the map's
  low end is not the crack colour);
- the scalar bars are dark text on a light ground with titles and units, and
  the time is written (the time text differs between two outputs);
- --zoom-impact frames the striker/notch zone (its window, at least twice
  the scale of the full view, the crack inside the frame), --animate writes
  a frame per output and calls ffmpeg (a stub here) for the movie, and an
  aborting pvbatch is retried once, then reported with its exit code.
The 90%/97%/2% limits are the design's statements, with room for the
anti-aliased edges of discs and the particles the striker covers.
ParaView and xvfb-run missing: skipped (exit 77)."""
import os
import re
import shutil
import stat
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "lib"))
from hybeam_test import *

if not shutil.which("pvbatch") or not shutil.which("xvfb-run"):
    print("ParaView (pvbatch) or xvfb-run not installed: skipped")
    raise SystemExit(77)
import numpy as np
from PIL import Image
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet
from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy

RENDER = os.path.join(SRC, "scripts", "render.py")
W, H = 1600, 600

folder = run(case("notched_beam/notched_beam.prm"), "run/end time=0.0003",
             "run/output interval=0.0001")


def render(*args, env=None):
    """xvfb-run -a pvbatch scripts/render.py ARGS, as docs/paraview.md shows it."""
    p = subprocess.run(["xvfb-run", "-a", "pvbatch", RENDER] + list(args), capture_output=True,
                       text=True, timeout=900, env=dict(os.environ, **(env or {})))
    print(" ".join(["render.py"] + list(args)), f"-> exit {p.returncode}")
    print(p.stdout[-1500:], p.stderr[-1500:])
    return p


def camera(stdout):
    """(pixels per metre, centre x, centre y [m]) the script printed."""
    m = re.search(r"camera: ([-0-9.e+]+) pixels/mm, x ([-0-9.e+]+) mm, y ([-0-9.e+]+) mm", stdout)
    return (float(m.group(1)) * 1e3, float(m.group(2)) * 1e-3, float(m.group(3)) * 1e-3) if m else None


def to_pixels(points, cam):
    ppm, cx, cy = cam
    return (np.rint(W / 2 + (points[:, 0] - cx) * ppm).astype(int),
            np.rint(H / 2 - (points[:, 1] - cy) * ppm).astype(int))


def last_output(run_folder):
    """Block name -> (points, point data dict) of the last output."""
    steps = sorted(f for f in os.listdir(os.path.join(run_folder, "steps")) if f.endswith(".vtm"))
    r = vtkXMLMultiBlockDataReader()
    r.SetFileName(os.path.join(run_folder, "steps", steps[-1]))
    r.Update()
    root, out = r.GetOutput(), {}
    for i in range(root.GetNumberOfBlocks()):
        b = root.GetBlock(i)
        name = root.GetMetaData(i).Get(vtkCompositeDataSet.NAME())
        pieces = [b.GetBlock(k) for k in range(b.GetNumberOfBlocks())] if b.IsA(
            "vtkMultiBlockDataSet") else [b]
        pieces = [p for p in pieces if p is not None and p.GetNumberOfPoints()]
        if pieces:
            pd = pieces[0].GetPointData()
            out[name] = (np.concatenate([vtk_to_numpy(p.GetPoints().GetData()) for p in pieces]),
                         {pd.GetArrayName(k): np.concatenate(
                             [vtk_to_numpy(p.GetPointData().GetArray(pd.GetArrayName(k)))
                              for p in pieces]) for k in range(pd.GetNumberOfArrays())})
    return out


def at(img, px, py, r=1):
    """The pixels within r of each (px, py), as an (n, (2r+1)^2, 3) array."""
    px, py = np.clip(px, r, W - 1 - r), np.clip(py, r, H - 1 - r)
    return np.stack([img[py + j, px + i] for j in range(-r, r + 1) for i in range(-r, r + 1)], 1)


def background(p):
    return np.all(p >= 245, axis=-1)


def crack_coloured(p):
    return np.all(p <= 60, axis=-1)


data = last_output(folder)
body = np.concatenate([data["fem"][0], data["sph"][0]])
sph, fields = data["sph"]
broken = fields["broken_springs"] > 0
check(broken.sum() >= 4, f"the run has particles with broken springs: {broken.sum()}")
spacing = 0.0005  # cases/notched_beam: sph/particle spacing

# 1. The full view of the last output, as the docs show it (run folder).
full = os.path.join(SCRATCH, "full.png")
p = render(folder, "--output", full)
check(p.returncode == 0 and os.path.exists(full), f"rendered {full} (exit {p.returncode})")
cam = camera(p.stdout)
check(cam is not None, "the script prints its camera")
img = np.asarray(Image.open(full).convert("RGB")).astype(int)
check(img.shape == (H, W, 3), f"picture {img.shape[1]} x {img.shape[0]} pixels (default 1600 x 600)")
m = re.search(r"window: x ([-0-9.e+]+) \.\. ([-0-9.e+]+) mm", p.stdout)
x0, x1 = float(m.group(1)) * 1e-3, float(m.group(2)) * 1e-3
check(abs(x0 - body[:, 0].min()) < 1e-6 and abs(x1 - body[:, 0].max()) < 1e-6,
      f"window x {x0 * 1e3:.3f} .. {x1 * 1e3:.3f} mm = the body's extent "
      f"{body[:, 0].min() * 1e3:.3f} .. {body[:, 0].max() * 1e3:.3f} mm (1e-3 mm)")
fem = data["fem"][0]
fx, fy = to_pixels(fem, cam)
on_body = ~background(at(img, fx, fy, 0)[:, 0])
check(on_body.mean() >= 0.95, f"FE nodes on non-background pixels: {on_body.mean():.1%} (>= 95%)")
span = (fx.max() - fx.min()) / W
check(span >= 0.9, f"the beam spans {span:.1%} of the width (>= 90%)")

# Away from the body, between the title and the bar strips: background.
bx, by = to_pixels(body, cam)
striker = data["striker"][0]
sx, sy = to_pixels(striker, cam)
mask = np.zeros((H, W), bool)
reach = int(np.ceil(2 * spacing * cam[0])) + 3  # a cell or two particles, and the edges
for x, y in zip(np.concatenate([bx, sx]), np.concatenate([by, sy])):
    mask[max(0, y - reach):y + reach + 1, max(0, x - reach):x + reach + 1] = True
sx_in = (sx >= 0) & (sx < W)
mask[:, sx[sx_in].min():sx[sx_in].max() + 1] |= (np.arange(H)[:, None] <= by.max())  # striker inside
top, bottom = by.min() - reach, by.max() + reach
band = np.zeros((H, W), bool)
band[max(0, top):min(H, bottom)] = True
away = band & ~mask
frac = background(img[away]).mean()
check(frac >= 0.97, f"background (white) at {frac:.1%} of the {away.sum()} pixels away from the "
                    f"body (>= 97%)")

# The crack: particles with broken springs in the crack colour.
px, py = to_pixels(sph, cam)
hit = crack_coloured(at(img, px[broken], py[broken], 1)).any(axis=1)
check(hit.mean() >= 0.9, f"crack colour at {hit.sum()} of the {broken.sum()} particles with "
                         f"broken springs (>= 90%)")
far = np.array([np.min(np.linalg.norm(sph[broken] - q, axis=1)) > 2 * spacing for q in sph])
intact = (~broken) & (fields["damage"] < 0.5) & far & (sph[:, 1] < striker[:, 1].min())
dark = crack_coloured(at(img, px[intact], py[intact], 0)[:, 0])
check(intact.sum() > 100 and dark.mean() <= 0.02,
      f"crack colour at {dark.mean():.2%} of {intact.sum()} intact low-damage particles away from "
      f"the crack (<= 2%)")

# Scalar bars below the body: dark text on light, titles with units.
strip = img[min(H - 1, bottom + 5):]
lum = strip.mean(axis=-1)
check(np.median(lum) >= 240 and (lum < 80).sum() >= 300,
      f"bar strip: median brightness {np.median(lum):.0f} (>= 240, light), {int((lum < 80).sum())} "
      f"dark pixels (>= 300: text)")
check("scalar bars: equivalent plastic strain [-]; damage [-]" in p.stdout,
      "bar titles with units: 'equivalent plastic strain [-]', 'damage [-]'")

# 2. Zoom on the impact zone: the window is the striker's x range (with
# the notch, at midspan, and the crack inside it) widened by 2.5 beam
# thicknesses (H = 8 mm) each side (docs/paraview.md).
zoom = os.path.join(SCRATCH, "zoom.png")
z = render(folder, "--zoom-impact", "--output", zoom)
zcam = camera(z.stdout)
m = re.search(r"window: x ([-0-9.e+]+) \.\. ([-0-9.e+]+) mm", z.stdout)
zx0, zx1 = (float(m.group(1)) * 1e-3, float(m.group(2)) * 1e-3) if m else (0, 0)
ex0, ex1 = striker[:, 0].min() - 2.5 * 0.008, striker[:, 0].max() + 2.5 * 0.008
check(z.returncode == 0 and abs(zx0 - ex0) < 1e-6 and abs(zx1 - ex1) < 1e-6,
      f"--zoom-impact: window x {zx0 * 1e3:.3f} .. {zx1 * 1e3:.3f} mm = the striker's "
      f"{ex0 * 1e3:.3f} .. {ex1 * 1e3:.3f} mm widened by 2.5 H (1e-3 mm)")
check(zcam is not None and zcam[0] >= 2 * cam[0],
      f"--zoom-impact: {zcam[0] * 1e-3 if zcam else 0:.3g} pixels/mm, >= 2 x the full view's "
      f"{cam[0] * 1e-3:.3g}")
if zcam:
    zimg = np.asarray(Image.open(zoom).convert("RGB")).astype(int)
    zx, zy = to_pixels(sph[broken], zcam)
    inside = (zx >= 0) & (zx < W) & (zy >= 0) & (zy < H)
    zhit = crack_coloured(at(zimg, zx, zy, 1)).any(axis=1) & inside
    check(zhit.mean() >= 0.9, f"zoom: the crack in the frame, crack colour at {zhit.mean():.0%} of "
                              f"the particles with broken springs (>= 90%)")

# 3. Animation: a frame per output, the movie through ffmpeg (a stub that
# records its arguments and writes the file); the time text at the upper
# right, above the body, differs between the first and the last frame.
stub_dir = os.path.join(SCRATCH, "bin")
os.makedirs(stub_dir, exist_ok=True)
stub = os.path.join(stub_dir, "ffmpeg")
with open(stub, "w") as f:
    f.write('#!/bin/sh\necho "$@" > "$(dirname "$0")/ffmpeg_args"\nfor a; do last=$a; done\n'
            'echo movie > "$last"\n')
os.chmod(stub, os.stat(stub).st_mode | stat.S_IEXEC)
frames = os.path.join(SCRATCH, "anim", "beam.png")
an = render(folder, "--animate", "--output", frames,
            env={"PATH": stub_dir + os.pathsep + os.environ["PATH"]})
made = sorted(f for f in os.listdir(os.path.dirname(frames)) if re.fullmatch(r"beam-\d{4}\.png", f))
n_out = len([f for f in os.listdir(os.path.join(folder, "steps")) if f.endswith(".vtm")])
args_file = os.path.join(stub_dir, "ffmpeg_args")
args = open(args_file).read() if os.path.exists(args_file) else ""
check(an.returncode == 0 and len(made) == n_out, f"--animate: {len(made)} frames for {n_out} outputs")
check("beam-%04d.png" in args and os.path.exists(os.path.join(SCRATCH, "anim", "beam.mp4")),
      f"--animate: ffmpeg called on the frames for beam.mp4 ({args.strip()})")
if len(made) == n_out:
    a0, a1 = (np.asarray(Image.open(os.path.join(SCRATCH, "anim", f)).convert("RGB")).astype(int)
              for f in (made[0], made[-1]))
    acam = camera(an.stdout)
    _, ay = to_pixels(body, acam)
    corner = (slice(0, max(0, ay.min() - reach)), slice(3 * W // 4, W))
    text_px = (a1[corner].mean(axis=-1) < 128).sum()
    changed = np.any(a0[corner] != a1[corner], axis=-1).sum()
    check(text_px >= 100 and changed >= 50,
          f"time text at the upper right: {text_px} dark pixels (>= 100), {changed} differ "
          f"between the first and the last frame (>= 50)")
    check("t = 0 ms" in an.stdout and "t = 0.3 ms" in an.stdout, "frames at t = 0 and 0.3 ms")

# 4. pvbatch aborting: retried once in a fresh process, else reported.
# The retried picture is drawn with --crack none: a control for the crack
# check above, which must then find no crack colour at the particles with
# broken springs.
retry = os.path.join(SCRATCH, "retry.png")
once = render(folder, "--crack", "none", "--output", retry, env={"HYBEAM_RENDER_ABORT": "first"})
check(once.returncode == 0 and "retrying once" in once.stdout and os.path.exists(retry),
      f"one abort: retried and rendered (exit {once.returncode})")
if os.path.exists(retry) and camera(once.stdout) == cam:
    rimg = np.asarray(Image.open(retry).convert("RGB")).astype(int)
    miss = crack_coloured(at(rimg, px[broken], py[broken], 1)).any(axis=1)
    check(miss.mean() <= 0.1, f"control, --crack none: crack colour at {miss.sum()} of the "
                              f"{broken.sum()} particles with broken springs (<= 10%)")
else:
    check(False, "control picture with the full view's camera")
twice = render(folder, "--output", os.path.join(SCRATCH, "never.png"), "--size", "400x200",
               env={"HYBEAM_RENDER_ABORT": "always"})
check(twice.returncode == 1 and "failed twice" in twice.stderr and "SIGABRT" in twice.stderr
      and "test abort" in twice.stderr,
      f"two aborts: exit {twice.returncode} (1) with the exit code and pvbatch's stderr")
bad = render(folder, "--field", "nonsense")
check(bad.returncode == 2 and "not a field" in bad.stderr, f"a bad --field: exit {bad.returncode} (2)")
finish()
