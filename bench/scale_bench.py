#!/usr/bin/env python3
"""Scale (issue 19, item 4): a 1M-triangle scene at 1920x1080 with three
shadowed lights, rendered by the native renderer as raster + ray shadows and
as raytrace, each in a process of its own: the whole process's wall time,
the render's own time (as `shadecheck render` prints it), the peak memory
(the child's maximum resident set, from the kernel), the peak per triangle,
and the memory estimate the loader checks a scene against
(docs/scene-format.md: 128 MiB + 256 B x triangles + 80 B x pixels).
With --povray, also `reference povray` with its exposure probe and with
`--exposure bound` (no probe: one process).

    python3 bench/scale_bench.py [--binary build/shadecheck]
                                 [--scene bench/scenes/teapot-1m-floor.json]
                                 [--repeat 2] [--povray]

Triangles are counted from the scene file (a teapot of s subdivisions is
64 s^2 - 8 s triangles; plane and box are 2 and 12; any other shape is an
error). Exit status 1
when a render fails or a peak exceeds the estimate, else 0.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHAPE_TRIANGLES = {"plane": 2, "box": 12}


def triangles(scene):
    """The scene's triangle count; a shape it cannot count is an error."""
    n = 0
    for o in scene["objects"]:
        if o["shape"] == "teapot":
            # 32 patches of s x s quads, two triangles each, less one triangle
            # per quad along each of the 8 collapsed patch edges (scene/teapot.cpp):
            # 102 080 at s = 40 and 1 015 056 at s = 126, as raytrace_bench prints.
            s = o.get("subdivisions", 6)
            n += 64 * s * s - 8 * s
        elif o["shape"] in SHAPE_TRIANGLES:
            n += SHAPE_TRIANGLES[o["shape"]]
        else:
            sys.exit(f"scale bench: cannot count the triangles of a '{o['shape']}'")
    return n


def run_measured(cmd):
    """(wall seconds, peak resident set in KB from wait4, output) of one child process."""
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    out = p.stdout.read().decode(errors="replace")
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
        sys.exit(f"{' '.join(cmd)}: failed (status {status})\n{out[-2000:]}")
    return wall, usage.ru_maxrss, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default=str(ROOT / "build" / "shadecheck"))
    ap.add_argument("--scene", default=str(ROOT / "bench" / "scenes" / "teapot-1m-floor.json"))
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--povray", action="store_true", help="also reference povray, probe and bound")
    a = ap.parse_args()
    scene = json.loads(Path(a.scene).read_text())
    tris = triangles(scene)
    pixels = scene["image"]["width"] * scene["image"]["height"]
    lights = sum(1 for l in scene["lights"] if l.get("shadows", True))
    estimate_kb = (128 * 2**20 + 256 * tris + 80 * pixels) / 1024
    print(f"scale bench: {Path(a.scene).name}, {tris:,} triangles, "
          f"{scene['image']['width']}x{scene['image']['height']}, {lights} shadowed lights, "
          f"{a.repeat} runs each; load average {os.getloadavg()[0]:.2f}")
    print(f"memory estimate (docs/scene-format.md): {estimate_kb / 1024:.0f} MiB")
    runs = [("raster + ray shadows", ["render", a.scene, "--method", "raster", "--shadows", "ray"]),
            ("raytrace", ["render", a.scene, "--method", "raytrace"])]
    if a.povray:
        runs += [("POV-Ray, probe", ["reference", "povray", a.scene]),
                 ("POV-Ray, --exposure bound", ["reference", "povray", a.scene,
                                                "--exposure", "bound"])]
    print(f"{'run':28} {'wall s':>8} {'own s':>8} {'peak MiB':>9} {'B/triangle':>11}  within estimate")
    over = False
    with tempfile.TemporaryDirectory(prefix="scale-bench-") as tmp:
        for name, args in runs:
            walls, owns, peaks = [], [], []
            for k in range(a.repeat):
                out_file = os.path.join(tmp, f"out{k}.exr")
                wall, peak_kb, out = run_measured([a.binary] + args + ["-o", out_file])
                m = re.search(r" in ([0-9.]+) s ->", out) or re.search(r"; ([0-9.]+) s \(", out)
                walls.append(wall)
                owns.append(float(m.group(1)) if m else float("nan"))
                peaks.append(peak_kb)
            peak = max(peaks)
            native = args[0] == "render"
            within = peak <= estimate_kb if native else None
            over |= within is False
            print(f"{name:28} {statistics.median(walls):8.2f} {statistics.median(owns):8.3f} "
                  f"{peak / 1024:9.0f} {peak * 1024 / tris:11.0f}  "
                  f"{'-' if within is None else ('yes' if within else 'NO')}")
    print("own s: the render's time as the command prints it (POV-Ray: its processes'); "
          "B/triangle: the whole peak over the triangles (pixels and the fixed part included)")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
