#!/usr/bin/env python3
"""Process start-up of the shadecheck command (issue 19: <= 50 ms).

Runs each command REPEAT times (default 20) and prints, per command, the
median and the fastest wall-clock time of the whole process, its mean CPU
time (user + system, from the kernel's accounting of the child), and the
goal. On a shared machine the CPU time is the steadier figure; wall time
includes waiting for a core.

    python3 bench/startup_bench.py [--binary build/shadecheck] [--repeat 20]

The commands: `--version`; `render` of a built-in scene (phong-m11) made
16x16, so that the render and the comparison cost next to nothing and what
is timed is the process: start-up, reading the scene, writing or reading the
files; `render` of the same at its own 256x256 for scale; `compare` of two
16x16 EXRs and of two PNGs (the raster and raytrace renders). It also prints how many shared libraries `ldd`
lists for the executable. Exit status 0; it is a measurement, not a test.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOAL_MS = 50.0


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def measure(cmd, repeat):
    walls = []
    cpu0 = child_cpu()
    for _ in range(repeat):
        t0 = time.perf_counter()
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        walls.append(time.perf_counter() - t0)
        if p.returncode not in (0, 2):  # compare exits 2 on a failed gate
            sys.exit(f"startup_bench: {' '.join(cmd)} failed ({p.returncode}): {p.stderr.decode()}")
    cpu = (child_cpu() - cpu0) / repeat
    return statistics.median(walls), min(walls), cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default=str(ROOT / "build" / "shadecheck"))
    ap.add_argument("--repeat", type=int, default=20)
    a = ap.parse_args()
    exe = a.binary
    full_scene = str(ROOT / "scenes" / "phong-m11.json")
    with tempfile.TemporaryDirectory(prefix="shadecheck-startup-") as tmp:
        t = Path(tmp)
        doc = json.loads(Path(full_scene).read_text())
        doc["image"]["width"] = doc["image"]["height"] = 16
        scene = str(t / "phong-m11-16.json")
        Path(scene).write_text(json.dumps(doc))
        for method in ("raster", "raytrace"):
            subprocess.run([exe, "render", scene, "-o", str(t / f"{method}.exr"), "--png",
                            str(t / f"{method}.png"), "--method", method, "-q"], check=True)
        commands = [
            ("--version", [exe, "--version"]),
            ("render -> EXR + PNG", [exe, "render", scene, "-o", str(t / "out.exr"), "--png",
                                     str(t / "out.png"), "-q"]),
            ("render 256x256 (scale)", [exe, "render", full_scene, "-o", str(t / "big.exr"), "--png",
                                        str(t / "big.png"), "-q"]),
            ("compare EXR", [exe, "compare", str(t / "raster.exr"), str(t / "raytrace.exr")]),
            ("compare PNG", [exe, "compare", str(t / "raster.png"), str(t / "raytrace.png")]),
        ]
        libs = subprocess.run(["ldd", exe], capture_output=True, text=True).stdout
        count = sum(1 for line in libs.splitlines() if "=>" in line or line.strip().startswith("/"))
        print(f"shadecheck start-up, {a.repeat} runs each; {exe} maps {count} shared libraries "
              f"(ldd); load average {os.getloadavg()[0]:.2f}")
        print(f"{'command':<24} {'median wall ms':>15} {'fastest ms':>11} {'CPU ms':>8} {'goal ms':>8}")
        for name, cmd in commands:
            med, best, cpu = measure(cmd, a.repeat)
            goal = "" if "scale" in name else "<= %g" % GOAL_MS
            print(f"{name:<24} {1e3 * med:>15.1f} {1e3 * best:>11.1f} {1e3 * cpu:>8.1f} {goal:>8}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
