#!/usr/bin/env python3
"""Hashes of every native render of the built-in suite, to show that a change
to the renderer changed no pixel.

For every scene in scenes/*.json and every option combination that
`shadecheck render` offers (docs/cli.md): --method raster|raytrace, --shading
flat|gouraud|phong|auto, and for scenes with a shadowed light --shadows
ray|map|none (map with the rasterizer only; the default map settings), it
renders the scene to OpenEXR and prints one line per render:

    SCENE METHOD.SHADING.SHADOWS SHA256

The hash covers the EXR's pixel data as written (the offset table and the
compressed chunks of all eight channels) and every header attribute except the two
that differ between two runs of the same render: `shadecheck:render_seconds`
and `capDate` (the date and time of writing). The writer is deterministic otherwise (zip compression of the
same floats gives the same bytes); `--determinism` renders everything twice
and fails if any hash differs, which checks that claim.

    bench/render_hashes.py > base.txt              # record
    bench/render_hashes.py --check base.txt        # compare: exit 1 on any difference

Exit status: 0 all hashes as expected, 1 a difference (each one printed), 2 a
render failed or the input is unusable.
"""
import argparse
import concurrent.futures
import hashlib
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
METHODS = ("raster", "raytrace")
SHADINGS = ("flat", "gouraud", "phong", "auto")
SHADOWS = ("ray", "map", "none")
VOLATILE = {b"shadecheck:render_seconds", b"capDate"}  # the render time, the date (OIIO DateTime)
EXR_MAGIC = 20000630


def exr_pixel_hash(path):
    """SHA-256 of an OpenEXR file less its volatile attributes."""
    data = Path(path).read_bytes()
    if len(data) < 8 or struct.unpack_from("<i", data, 0)[0] != EXR_MAGIC:
        raise ValueError(f"{path}: not an OpenEXR file (no magic number)")
    h = hashlib.sha256()
    h.update(data[:8])
    pos = 8
    while True:
        end = data.index(b"\0", pos)
        name = data[pos:end]
        pos = end + 1
        if not name:
            break  # the header ends with an empty attribute name
        end = data.index(b"\0", pos)
        kind = data[pos:end]
        pos = end + 1
        (size,) = struct.unpack_from("<i", data, pos)
        pos += 4
        value = data[pos : pos + size]
        pos += size
        if name not in VOLATILE:
            h.update(name + b"\0" + kind + b"\0" + struct.pack("<i", size) + value)
    h.update(data[pos:])  # offset table and chunks: the pixels
    return h.hexdigest()


def scene_has_shadows(path):
    import json

    with open(path) as f:
        scene = json.load(f)
    return any(light.get("shadows", False) for light in scene.get("lights", []))


def combinations(scenes):
    for scene in scenes:
        shadowed = scene_has_shadows(scene)
        for method in METHODS:
            for shading in SHADINGS:
                for shadows in SHADOWS if shadowed else (None,):
                    if method == "raytrace" and shadows == "map":
                        continue  # refused: shadow maps are a rasterizer technique
                    yield scene, method, shading, shadows


def label(method, shading, shadows):
    return f"{method}.{shading}.{shadows or 'scene'}"


def render(binary, tmp, job):
    scene, method, shading, shadows = job
    out = Path(tmp) / f"{scene.stem}.{label(method, shading, shadows)}.exr"
    cmd = [str(binary), "render", str(scene), "-o", str(out), "-q", "--method", method,
           "--shading", shading]
    if shadows:
        cmd += ["--shadows", shadows]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {proc.returncode}: {proc.stderr.strip()}")
    digest = exr_pixel_hash(out)
    out.unlink()
    return f"{scene.stem} {label(method, shading, shadows)} {digest}"


def run_all(binary, scenes, jobs):
    with tempfile.TemporaryDirectory(prefix="shadecheck-hashes-") as tmp:
        with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
            return list(pool.map(lambda j: render(binary, tmp, j), combinations(scenes)))


def parse(lines, where):
    table = {}
    for n, line in enumerate(lines, 1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) != 3:
            raise ValueError(f"{where}:{n}: expected 'SCENE METHOD SHA256', found {line!r}")
        table[(fields[0], fields[1])] = fields[2]
    return table


def check(expected, actual):
    """Prints every difference; returns how many there are."""
    bad = 0
    for key in sorted(expected.keys() | actual.keys()):
        e, a = expected.get(key), actual.get(key)
        if e != a:
            bad += 1
            print(f"DIFFERS {key[0]} {key[1]}: expected {e or 'no render'}, found {a or 'no render'}")
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--binary", default=str(ROOT / "build" / "shadecheck"),
                    help="the shadecheck executable (default: build/shadecheck)")
    ap.add_argument("--scenes-dir", default=str(ROOT / "scenes"))
    ap.add_argument("--check", metavar="FILE", help="compare against a saved list; exit 1 on any difference")
    ap.add_argument("--output", metavar="FILE", help="also write the list to FILE")
    ap.add_argument("--determinism", action="store_true",
                    help="render everything twice and fail if any hash differs")
    ap.add_argument("--jobs", type=int, default=2, help="renders in flight (default 2)")
    args = ap.parse_args()

    scenes = sorted(Path(args.scenes_dir).glob("*.json"))
    if not scenes:
        print(f"render_hashes: no scene: {args.scenes_dir}/*.json matches nothing", file=sys.stderr)
        return 2
    if not os.access(args.binary, os.X_OK):
        print(f"render_hashes: {args.binary}: not an executable (build the shadecheck target)",
              file=sys.stderr)
        return 2
    try:
        lines = run_all(args.binary, scenes, args.jobs)
        actual = parse(lines, "render")
        if args.determinism:
            again = parse(run_all(args.binary, scenes, args.jobs), "second render")
            if check(actual, again):
                print("render_hashes: a second render of the same scene hashed differently",
                      file=sys.stderr)
                return 1
        if args.output:
            Path(args.output).write_text("\n".join(lines) + "\n")
        if args.check:
            expected = parse(Path(args.check).read_text().splitlines(), args.check)
            bad = check(expected, actual)
            print(f"render_hashes: {len(actual) - bad} identical, {bad} different "
                  f"({len(actual)} renders, {len(expected)} expected)")
            return 1 if bad else 0
        print("\n".join(lines))
        return 0
    except (RuntimeError, ValueError, OSError) as e:
        print(f"render_hashes: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
