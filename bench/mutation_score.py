#!/usr/bin/env python3
"""The mutation score of `shadecheck validate` (issue 13, item 4).

Plants the named bugs of bench/mutants.json one at a time in a scratch copy
of the source tree, rebuilds `shadecheck`, runs `validate`, and reports which
comparison caught each bug, the bug's effect on the suite's images, and the
score = caught / (mutants whose effect exceeds 1e-4).

    python3 bench/mutation_score.py [--source DIR] [--scratch DIR] [--build-dir DIR]
                                    [--only NAME...] [--jobs N] [--out FILE.md]
    python3 bench/mutation_score.py --check [--source DIR]   # every snippet matches once

Exit status: 0 when every mutant with an effect above 1e-4 is caught; 2 when
at least one such mutant is missed; 1 when the run cannot be trusted (a
snippet that does not occur exactly once, a mutant that does not compile,
a baseline that does not pass, a tree that is not clean after a revert).
Python 3 standard library only. See docs/mutation.md.
"""

import argparse
import concurrent.futures
import datetime
import filecmp
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
MUTANTS_FILE = os.path.join(HERE, "mutants.json")
FIELDS = ("name", "area", "file", "find", "replace", "why")
EQUIVALENT = 1e-4          # an effect at most this large is "equivalent" (issue 13)
CAUGHT_BY_SHOWN = 3        # failing comparisons listed per mutant in the table
VALIDATE_TIMEOUT = 30 * 60  # seconds allowed to one `shadecheck validate`
BUILD_TIMEOUT = 30 * 60


class Failure(Exception):
    """A condition that makes the run untrustworthy: reported, exit 1."""


def log(message):
    stamp = datetime.datetime.now().strftime("%H:%M:%S")
    sys.stderr.write(f"[{stamp}] {message}\n")
    sys.stderr.flush()


# --- the mutant list -----------------------------------------------------------

def load_mutants(path=MUTANTS_FILE):
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    if doc.get("format") != "shadecheck-mutants/1":
        raise Failure(f"{path}: expected format 'shadecheck-mutants/1', found {doc.get('format')!r}")
    mutants, seen, problems = doc.get("mutants", []), set(), []
    for k, m in enumerate(mutants):
        missing = [f for f in FIELDS if not isinstance(m.get(f), str)]
        if missing:
            problems.append(f"{path}: mutants[{k}]: expected string fields {', '.join(missing)}")
            continue
        if m["name"] in seen:
            problems.append(f"{path}: mutants[{k}]: the name {m['name']!r} is used twice")
        seen.add(m["name"])
        if m["find"] == m["replace"]:
            problems.append(f"{path}: mutant {m['name']!r}: 'replace' equals 'find' (no change)")
        if not m["find"]:
            problems.append(f"{path}: mutant {m['name']!r}: 'find' is empty")
    if problems:
        raise Failure("\n".join(problems))
    return mutants


def snippet_problems(mutants, root):
    """Every mutant whose snippet does not occur exactly once in its file."""
    problems = []
    for m in mutants:
        path = os.path.join(root, m["file"])
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            problems.append(f"mutant {m['name']!r}: cannot read {path}: {e.strerror}")
            continue
        n = text.count(m["find"])
        if n != 1:
            first = m["find"].splitlines()[0] if m["find"].strip() else repr(m["find"])
            problems.append(f"mutant {m['name']!r}: expected its snippet exactly once in "
                            f"{m['file']}, found it {n} times (snippet starts: {first.strip()!r})")
    return problems


def check(mutants, root):
    problems = snippet_problems(mutants, root)
    if problems:
        raise Failure("the mutant list no longer matches the source "
                      f"({len(problems)} of {len(mutants)}):\n  " + "\n  ".join(problems))
    areas = sorted({m["area"] for m in mutants})
    print(f"{len(mutants)} mutants in {len(areas)} areas: every snippet occurs exactly once "
          f"in {root}")


# --- the scratch copy ----------------------------------------------------------

def run(cmd, cwd=None, env=None, timeout=None, capture=True):
    return subprocess.run(cmd, cwd=cwd, env=env, timeout=timeout, text=True,
                          stdout=subprocess.PIPE if capture else None,
                          stderr=subprocess.STDOUT if capture else None)


def git(root, *args):
    r = run(["git", "-C", root, "-c", "user.name=mutation_score", "-c",
             "user.email=mutation_score@localhost", *args])
    if r.returncode != 0:
        raise Failure(f"git {' '.join(args)} in {root}: exit {r.returncode}: {r.stdout.strip()}")
    return r.stdout


def sync_tree(source, dest):
    """Copies the files git tracks in `source` (their working-tree contents)
    into `dest`; unchanged files keep their time stamps, so a kept build stays
    incremental, and a changed one gets the time of the copy (not the
    source's: a file an interrupted run left mutated would otherwise come
    back with a time older than the mutant's objects, and the build would
    keep them). Files in `dest` that are not tracked are removed, apart from
    build*/ and .git/."""
    tracked = [p for p in git(source, "ls-files", "-z").split("\0") if p]
    os.makedirs(dest, exist_ok=True)
    wanted = set()
    for rel in tracked:
        src = os.path.join(source, rel)
        if not os.path.isfile(src):  # deleted in the working tree
            continue
        wanted.add(rel)
        dst = os.path.join(dest, rel)
        if os.path.isfile(dst) and filecmp.cmp(src, dst, shallow=False):
            continue
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copy(src, dst)
    for top, dirs, files in os.walk(dest):
        rel_top = os.path.relpath(top, dest)
        if rel_top == ".":
            dirs[:] = [d for d in dirs if d != ".git" and not d.startswith("build")]
        for f in files:
            rel = os.path.normpath(os.path.join(rel_top, f))
            if rel not in wanted:
                os.remove(os.path.join(top, f))
    # A private repository in the copy: `git status` proves each revert.
    if not os.path.isdir(os.path.join(dest, ".git")):
        git(dest, "init", "-q")
    with open(os.path.join(dest, ".git", "info", "exclude"), "w") as f:
        f.write("/build/\n/build-*/\n")
    git(dest, "add", "-A")
    git(dest, "commit", "-q", "--allow-empty", "-m", "mutation_score baseline")
    return len(wanted)


def tree_is_clean(root):
    return git(root, "status", "--porcelain", "--untracked-files=all").strip() == ""


class Applied:
    """Plants one mutant; restores the file's exact bytes on exit."""

    def __init__(self, root, mutant):
        self.path = os.path.join(root, mutant["file"])
        self.mutant = mutant

    def __enter__(self):
        with open(self.path, "rb") as f:
            self.original = f.read()
        text = self.original.decode("utf-8")
        n = text.count(self.mutant["find"])
        if n != 1:
            raise Failure(f"mutant {self.mutant['name']!r}: expected its snippet exactly once in "
                          f"{self.mutant['file']}, found it {n} times")
        with open(self.path, "wb") as f:
            f.write(text.replace(self.mutant["find"], self.mutant["replace"]).encode("utf-8"))
        return self

    def __exit__(self, *exc):
        with open(self.path, "wb") as f:
            f.write(self.original)
        return False


# --- building and validating -----------------------------------------------------

def build_env(scratch_src):
    env = dict(os.environ)
    if "CCACHE_BASEDIR" not in env:
        # Paths under the base folder are hashed relative to the build folder,
        # so a copy laid out like the source tree hits the source's objects.
        env["CCACHE_BASEDIR"] = os.path.dirname(os.path.dirname(os.path.abspath(scratch_src)))
    return env


def configure(src, build, env):
    if os.path.isfile(os.path.join(build, "CMakeCache.txt")):
        return
    cmd = ["cmake", "--preset", "release", "-B", build]
    if shutil.which("ccache"):
        cmd += ["-DCMAKE_CXX_COMPILER_LAUNCHER=ccache", "-DCMAKE_C_COMPILER_LAUNCHER=ccache"]
    r = run(cmd, cwd=src, env=env, timeout=BUILD_TIMEOUT)
    if r.returncode != 0:
        raise Failure(f"configuring {src} failed (exit {r.returncode}):\n{tail(r.stdout, 30)}")


def build(build_dir, env, jobs):
    r = run(["cmake", "--build", build_dir, f"-j{jobs}", "--target", "shadecheck"], env=env,
            timeout=BUILD_TIMEOUT)
    return r.returncode == 0, r.stdout


def tail(text, n):
    return "\n".join(text.rstrip().splitlines()[-n:])


def has_keep_exr(binary):
    r = run([binary, "validate", "--help"])
    return "--keep-exr" in r.stdout


def validate(binary, src, out, jobs, cache_dir, keep_exr, suite_only):
    if os.path.isdir(out):
        shutil.rmtree(out)
    cmd = [binary, "validate", "--out", out, "--jobs", str(jobs), "-q",
           "--builtin-dir", os.path.join(src, "scenes")]
    if cache_dir:
        cmd += ["--cache-dir", cache_dir]
    if keep_exr:
        cmd.append("--keep-exr")
    if suite_only:
        cmd += ["--no-chart", "--no-atlas"]
    t = time.monotonic()
    try:
        r = run(cmd, cwd=src, timeout=VALIDATE_TIMEOUT)
        code, output = r.returncode, r.stdout
    except subprocess.TimeoutExpired as e:
        code, output = "timeout", (e.stdout or "") if isinstance(e.stdout, str) else ""
    seconds = time.monotonic() - t
    results = None
    path = os.path.join(out, "results.json")
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            results = json.load(f)
    return code, results, output, seconds


def default_cache_dir():
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "shadecheck")


def private_cache(mutant, baseline_cache, root):
    """A fresh cache for a mutant in exporters/: the reference cache's key
    does not cover the Blender driver, so a shared cache could serve the
    baseline's images to a driver mutant. The renderers the mutant cannot
    change are seeded from the baseline's cache (hard links; entries are
    verified by SHA-256 before use): a POV-Ray exporter mutant keeps Blender's
    entries, a Blender one POV-Ray's."""
    path = tempfile.mkdtemp(prefix="cache-", dir=root)
    f = mutant["file"]
    keep = "blender" if f.startswith("exporters/povray/") else (
        "povray" if f.startswith("exporters/blender/") else None)
    src = os.path.join(baseline_cache, keep) if keep else None
    if src and os.path.isdir(src):
        try:
            shutil.copytree(src, os.path.join(path, keep), copy_function=os.link)
        except (OSError, shutil.Error):
            shutil.rmtree(os.path.join(path, keep), ignore_errors=True)
            shutil.copytree(src, os.path.join(path, keep))
    return path


def affects_references(mutant):
    return mutant["file"].startswith("exporters/")


# --- reading results.json -----------------------------------------------------------

BAD = ("FAILURE", "ERROR")


def failing_rows(results):
    """'scene: comparison' for every gating comparison that FAILED or ERRORED,
    every scene that is an ERROR without one, then charts and atlas rows."""
    rows = []
    if not results:
        return rows
    for s in results.get("scenes", []):
        mine = [c for c in s.get("comparisons", [])
                if str(c.get("verdict", "")).upper() in BAD and c.get("gating", True)]
        rows += [f"{s.get('name')}: {c.get('id')}" for c in mine]
        if not mine and str(s.get("verdict", "")).upper() in BAD:
            errors = [r.get("id") for r in s.get("renders", []) if r.get("status") == "error"]
            rows.append(f"{s.get('name')}: {'render error ' + ', '.join(errors) if errors else s.get('verdict')}")
    for kind in ("charts", "atlas"):
        for c in results.get(kind, []) or []:
            if str(c.get("verdict", "")).upper() in BAD:
                rows.append(f"{kind[:-1] if kind == 'charts' else kind}: {c.get('name')}")
    return rows


def as_number(v):
    if isinstance(v, (int, float)):
        return float(v)
    if v in ("inf", "-inf", "nan"):
        return float(v)
    return None


def metric_values(results):
    """(scene, comparison, mask, metric) -> value, for the metrics that bound
    the change of an image from below: |Δ MAE|, |Δ RMSE| and |Δ max abs| of a
    comparison over all pixels are each at most max |mutant − baseline| of its
    images (the triangle inequality)."""
    out = {}
    for s in (results or {}).get("scenes", []):
        for c in s.get("comparisons", []):
            masks = ((c.get("metrics") or {}).get("masks")) or []
            # Only the mask of every pixel: the others come from the native
            # render's object ids, normals and shadows, which a renderer mutant
            # can move without changing any compared image.
            for m in (m for m in masks if m.get("name") == "all"):
                key = (s.get("name"), c.get("id"), m.get("name"))
                out[key + ("mae",)] = as_number(m.get("mae"))
                out[key + ("rmse",)] = as_number(m.get("rmse"))
                out[key + ("max_abs",)] = as_number((m.get("max_abs") or {}).get("error"))
    return out


def render_status(results):
    return {(s.get("name"), r.get("id")): r.get("status")
            for s in (results or {}).get("scenes", []) for r in s.get("renders", [])}


def metric_effect(base, mutant):
    """A lower bound of the effect from results.json alone (no --keep-exr)."""
    b, m = metric_values(base), metric_values(mutant)
    worst, where = 0.0, ""
    sb, sm = render_status(base), render_status(mutant)
    for key, status in sb.items():
        if status == "ok" and sm.get(key) != "ok":
            return math.inf, f"{key[0]}: {key[1]} not rendered"
    for key in set(b) | set(m):
        x, y = b.get(key), m.get(key)
        if x is None and y is None:
            continue
        if x is None or y is None or math.isnan(x) != math.isnan(y):
            d = math.inf
        elif math.isnan(x) or (math.isinf(x) and x == y):
            d = 0.0
        else:
            d = abs(y - x)
        if d > worst:
            worst, where = d, f"{key[0]}: {key[1]}"
    return worst, where


def exr_effect(binary, base_out, mutant_out, workdir, jobs):
    """max |mutant − baseline| over every kept EXR (scenes/NAME/RENDER.exr):
    identical files are 0 without opening them, the others go through
    `shadecheck compare` (colour channels, no FLIP, SSIM or shift)."""
    pairs, worst, where = [], 0.0, ""
    base_scenes = os.path.join(base_out, "scenes")
    for top, _, files in os.walk(base_scenes):
        for f in files:
            if not f.endswith(".exr"):
                continue
            a = os.path.join(top, f)
            rel = os.path.relpath(a, base_scenes)
            b = os.path.join(mutant_out, "scenes", rel)
            if not os.path.isfile(b):
                return math.inf, f"{rel} not rendered"
            if not filecmp.cmp(a, b, shallow=False):
                pairs.append((rel, a, b))

    def one(pair):
        rel, a, b = pair
        fd, out = tempfile.mkstemp(suffix=".json", dir=workdir)
        os.close(fd)
        try:
            r = run([binary, "compare", a, b, "--json", out, "--no-flip", "--no-ssim",
                     "--no-shift", "-q", "--fail", "1e30", "--warn", "1e30"])
            if r.returncode == 3:  # sizes or channels differ: as large as it gets
                return rel, math.inf
            with open(out, encoding="utf-8") as f:
                doc = json.load(f)
            values = [as_number((m.get("max_abs") or {}).get("error")) for m in doc.get("masks", [])]
            values = [math.inf if v is None or math.isnan(v) else v for v in values]
            nonfinite = any(m.get("nonfinite_b", 0) != m.get("nonfinite_a", 0)
                            for m in doc.get("masks", []))
            return rel, math.inf if nonfinite else max(values, default=0.0)
        except (OSError, ValueError):
            return rel, math.inf
        finally:
            os.remove(out)

    with concurrent.futures.ThreadPoolExecutor(max(1, jobs)) as pool:
        for rel, e in pool.map(one, pairs):
            if e > worst:
                worst, where = e, rel[:-4].replace(os.sep, ": ", 1)
    return worst, where


def native_renders(binary, src, dest, jobs):
    """Every suite scene rendered by the native ray tracer (the reference
    method) into DEST/NAME/native.raytrace.exr: without --keep-exr, the one
    way to see a renderer mutant's effect on an image that the suite compares
    only with an equally mutated one (a Gouraud scene's raster and ray-traced
    images share their vertex colours)."""
    if os.path.isdir(dest):
        shutil.rmtree(dest)
    scenes = sorted(f for f in os.listdir(os.path.join(src, "scenes")) if f.endswith(".json"))

    def one(f):
        name = f[:-5]
        os.makedirs(os.path.join(dest, "scenes", name), exist_ok=True)
        out = os.path.join(dest, "scenes", name, "native.raytrace.exr")
        cmd = [binary, "render", os.path.join(src, "scenes", f), "-o", out, "--method",
               "raytrace", "-q"]
        r = run(cmd)
        if r.returncode != 0:  # a scene asking for shadow maps: validate renders it with rays
            r = run(cmd + ["--shadows", "ray"])
        return r.returncode == 0

    with concurrent.futures.ThreadPoolExecutor(max(1, jobs)) as pool:
        return sum(pool.map(one, scenes))


# --- the report ------------------------------------------------------------------

def fmt_effect(row, lower_bound):
    e = row.get("effect")
    if e is None:
        return "–"
    text = "∞" if math.isinf(e) else ("0" if e == 0 else f"{e:.3g}")
    return ("≥ " + text) if lower_bound and e > 0 and not math.isinf(e) else text


def verdict(row):
    if row["status"] == "does not compile":
        return "does not compile"
    if row["caught"]:
        return "caught" if row["effect"] is None or row["effect"] > EQUIVALENT else \
            "caught (effect ≤ 1e-4)"
    if row["effect"] is not None and row["effect"] <= EQUIVALENT:
        return "equivalent"
    return "**MISSED**"


def score(rows):
    counted = [r for r in rows if r["status"] != "does not compile" and
               (r["effect"] is None or r["effect"] > EQUIVALENT)]
    caught = [r for r in counted if r["caught"]]
    return len(caught), len(counted)


def markdown(rows, info):
    lower = info["effect_method"] != "exr"
    lines = [
        f"Mutation score of `shadecheck validate`, {info['date']}, source {info['commit']}.",
        "",
        f"- effect: {info['effect_text']}",
        f"- run: {info['seconds'] / 60:.1f} min wall in all (copy and first build "
        f"{info['setup_seconds']:.0f} s, baseline validate {info['baseline_seconds']:.0f} s, "
        f"{len(rows)} mutants {info['mutants_seconds'] / 60:.1f} min); "
        f"`validate --jobs {info['jobs']}`{' --no-chart --no-atlas' if info['suite_only'] else ''}",
        "",
        "| # | mutant | area | effect (max abs) | caught by | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for k, r in enumerate(rows, 1):
        by = r["caught_by"][:CAUGHT_BY_SHOWN]
        more = len(r["caught_by"]) - len(by)
        text = "; ".join(f"`{x}`" for x in by) + (f" (+{more} more)" if more > 0 else "")
        if not text:
            text = r.get("note", "") or "–"
        lines.append(f"| {k} | {r['name']} | {r['area']} | {fmt_effect(r, lower)} | {text} | "
                     f"{verdict(r)} |")
    c, n = score(rows)
    pct = f" ({100.0 * c / n:.0f}%)" if n else ""
    lines += ["", f"**Score: {c} / {n}{pct}** caught of the mutants whose effect exceeds 1e-4."]
    missed = [r["name"] for r in rows if verdict(r) == "**MISSED**"]
    if missed:
        lines.append("Missed: " + ", ".join(missed) + ".")
    bad = [r["name"] for r in rows if r["status"] == "does not compile"]
    if bad:
        lines.append("Does not compile (a defect of the list): " + ", ".join(bad) + ".")
    return "\n".join(lines) + "\n"


def write_outputs(rows, info, out):
    text = markdown(rows, info)
    if out:
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        with open(out, "w", encoding="utf-8") as f:
            f.write(text)
        with open(os.path.splitext(out)[0] + ".json", "w", encoding="utf-8") as f:
            json.dump({"format": "shadecheck-mutation-score/1", "info": info, "mutants": rows}, f,
                      indent=2, default=lambda x: None)
    return text


# --- the run -------------------------------------------------------------------

def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--source", default=os.path.dirname(HERE),
                   help="source tree (a git checkout; default: this script's)")
    p.add_argument("--check", action="store_true",
                   help="only verify that every snippet occurs exactly once, then exit")
    p.add_argument("--scratch", help="scratch folder (default: SOURCE/build-mutants; kept, so a "
                   "second run builds incrementally)")
    p.add_argument("--build-dir", help="build folder (default: SCRATCH/src/build)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutants")
    p.add_argument("--jobs", type=int, default=2, help="validate --jobs and build -j (default 2)")
    p.add_argument("--cache-dir", help="the baseline's reference cache, shared by the renderer "
                   "mutants (default: validate's, ~/.cache/shadecheck)")
    p.add_argument("--suite-only", action="store_true",
                   help="validate with --no-chart --no-atlas (faster; the atlas's checks then "
                   "catch nothing)")
    p.add_argument("--out", help="write the Markdown table here (and FILE.json beside it)")
    a = p.parse_args(argv)
    source = os.path.abspath(a.source)
    try:
        mutants = load_mutants()
        if a.check:
            check(mutants, source)
            return 0
        if a.only:
            names = {m["name"] for m in mutants}
            unknown = [n for n in a.only if n not in names]
            if unknown:
                raise Failure(f"--only: no mutant named {', '.join(map(repr, unknown))}; "
                              f"expected one of: {', '.join(sorted(names))}")
            mutants = [m for m in mutants if m["name"] in a.only]
        check(mutants, source)
        return run_all(a, source, mutants)
    except Failure as e:
        sys.stderr.write(f"mutation_score: error: {e}\n")
        return 1


def run_all(a, source, mutants):
    t0 = time.monotonic()
    scratch = os.path.abspath(a.scratch or os.path.join(source, "build-mutants"))
    src = os.path.join(scratch, "src")
    build_dir = os.path.abspath(a.build_dir or os.path.join(src, "build"))
    runs = os.path.join(scratch, "runs")
    os.makedirs(runs, exist_ok=True)
    commit = git(source, "rev-parse", "--short", "HEAD").strip()
    dirty = git(source, "status", "--porcelain", "--untracked-files=no").strip()
    log(f"copying the tracked files of {source} ({commit}{', modified' if dirty else ''}) to {src}")
    n_files = sync_tree(source, src)
    check(mutants, src)
    env = build_env(src)
    log(f"{n_files} files; configuring and building shadecheck in {build_dir}")
    configure(src, build_dir, env)
    ok, output = build(build_dir, env, a.jobs)
    if not ok:
        raise Failure(f"the unmutated tree does not build:\n{tail(output, 30)}")
    binary = os.path.join(build_dir, "shadecheck")
    keep_exr = has_keep_exr(binary)
    setup_seconds = time.monotonic() - t0
    baseline_cache = os.path.abspath(a.cache_dir) if a.cache_dir else default_cache_dir()
    base_out = os.path.join(runs, "baseline")
    log(f"baseline validate{' --keep-exr' if keep_exr else ' (no --keep-exr in this build)'}")
    code, base, output, baseline_seconds = validate(binary, src, base_out, a.jobs, baseline_cache,
                                                    keep_exr, a.suite_only)
    if code != 0 or base is None:
        rows = failing_rows(base)
        raise Failure(f"the baseline validate must pass, it exited {code}"
                      + (": " + "; ".join(rows[:10]) if rows else "") + f"\n{tail(output, 20)}")
    base_native = os.path.join(runs, "baseline-native")
    if not keep_exr:
        log("baseline native renders (the effect of renderer mutants without --keep-exr)")
        native_renders(binary, src, base_native, a.jobs)
    skipped = [r.get("name") for r in base.get("renderers", []) if r.get("status") != "available"]
    info = {
        "date": datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "commit": commit + (" (with uncommitted changes)" if dirty else ""),
        "jobs": a.jobs, "suite_only": a.suite_only,
        "effect_method": "exr" if keep_exr else "metrics",
        "effect_text": (
            "max |mutant − baseline| over every render of every scene (`--keep-exr`)"
            if keep_exr else
            "`--keep-exr` is not in this build, so a lower bound: the largest change of a "
            "comparison's MAE, RMSE or max abs in results.json (each at most max |mutant − "
            "baseline| of its images) and, for mutants in renderer/, max |mutant − baseline| "
            "of every scene's native ray-traced image (`shadecheck render --method raytrace`)"),
        "renderers_skipped": skipped,
        "setup_seconds": setup_seconds, "baseline_seconds": baseline_seconds,
        "seconds": 0.0, "mutants_seconds": 0.0,
    }
    if skipped:
        log(f"warning: renderers skipped by the baseline: {', '.join(skipped)}")
    rows, t_mut = [], time.monotonic()
    for k, m in enumerate(mutants, 1):
        row = {"name": m["name"], "area": m["area"], "file": m["file"], "status": "",
               "exit_code": None, "caught": False, "caught_by": [], "effect": None,
               "effect_where": "", "native_effect": None, "note": "", "build_seconds": 0.0, "validate_seconds": 0.0}
        log(f"[{k}/{len(mutants)}] {m['name']} ({m['file']})")
        cache = None
        try:
            with Applied(src, m):
                t = time.monotonic()
                ok, output = build(build_dir, env, a.jobs)
                row["build_seconds"] = time.monotonic() - t
                if not ok:
                    row["status"] = "does not compile"
                    row["note"] = tail(output, 3).replace("|", "\\|").replace("\n", " ")[:200]
                else:
                    cache = private_cache(m, baseline_cache, scratch) if affects_references(m) \
                        else baseline_cache
                    out = os.path.join(runs, f"mutant-{k:02d}")
                    code, res, output, row["validate_seconds"] = validate(
                        binary, src, out, a.jobs, cache, keep_exr, a.suite_only)
                    row["exit_code"] = code
                    row["caught_by"] = failing_rows(res)
                    row["caught"] = code != 0
                    row["status"] = "ran"
                    if code not in (0, 2):
                        row["note"] = f"validate exit {code}: {tail(output, 2)}"[:200]
                    if keep_exr:
                        row["effect"], row["effect_where"] = exr_effect(
                            binary, base_out, out, scratch, a.jobs)
                    else:
                        row["effect"], row["effect_where"] = metric_effect(base, res)
                        if m["file"].startswith("renderer/"):
                            native_out = os.path.join(runs, f"native-{k:02d}")
                            native_renders(binary, src, native_out, a.jobs)
                            e, where = exr_effect(binary, base_native, native_out, scratch, a.jobs)
                            shutil.rmtree(native_out, ignore_errors=True)
                            if e > row["effect"]:
                                row["effect"], row["effect_where"] = e, where
                            row["native_effect"] = e
                    shutil.rmtree(out, ignore_errors=True)
        finally:
            if cache and cache != baseline_cache:
                shutil.rmtree(cache, ignore_errors=True)
            if not tree_is_clean(src):
                raise Failure(f"after reverting {m['name']!r} the scratch tree {src} is not clean:\n"
                              + git(src, "status", "--short"))
        log(f"    {row['status']}, exit {row['exit_code']}, effect {row['effect']} "
            f"({row['effect_where']}), caught by {row['caught_by'][:2]}, build "
            f"{row['build_seconds']:.0f} s, validate {row['validate_seconds']:.0f} s")
        rows.append(row)
        info["mutants_seconds"] = time.monotonic() - t_mut
        info["seconds"] = time.monotonic() - t0
        write_outputs(rows, info, a.out)
    text = write_outputs(rows, info, a.out)
    print(text, end="")
    if any(r["status"] == "does not compile" for r in rows):
        return 1
    return 2 if any(verdict(r) == "**MISSED**" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
