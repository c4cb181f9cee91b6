#!/usr/bin/env python3
"""How long `make validate` makes a user wait, beside issue 19's goals.

Runs `shadecheck validate` on the built-in suite:
  cold      an empty cache (a fresh XDG_CACHE_HOME): every reference rendered;
  warm      the same cache again: every item reused from the item store;
  no-reuse  the same cache with --no-reuse: every reference a cache hit, every
            native render and comparison made again (what warm was before the
            item store).
each --repeat times (cold with a new cache each time), and prints the median
and fastest wall time beside the goal, the time per renderer of the last run
(results.json `renderers[].seconds`, processes), the CPU time of the whole
process tree, and the load average before and after. Wall times on a shared
machine include waiting for a core: the load average says how much.

    python3 bench/validate_bench.py [--binary build/shadecheck] [--repeat 3]
                                    [--runs cold,warm,no-reuse]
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

GOALS = {"cold": 15.0, "warm": 3.0, "no-reuse": None}


def run(binary, out, cache_home, extra):
    env = dict(os.environ, XDG_CACHE_HOME=cache_home)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    p = subprocess.run([binary, "validate", "--out", out, "-q"] + extra, env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # Only a passing run is timed: a renderer that failed (an ERROR, exit 2)
    # would make a run look fast.
    if p.returncode != 0:
        sys.exit(f"validate exited {p.returncode} (expected 0: a timing of a failing run "
                 f"means nothing):\n{p.stdout[-2000:]}")
    with open(os.path.join(out, "results.json")) as f:
        results = json.load(f)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, results


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default="build/shadecheck")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--runs", default="cold,warm,no-reuse",
                    help="which runs, comma-separated (a build before the item store "
                         "has no --no-reuse: give cold,warm)")
    a = ap.parse_args()
    binary = os.path.abspath(a.binary)
    load0 = os.getloadavg()[0]
    rows = {}
    with tempfile.TemporaryDirectory(prefix="validate-bench-") as tmp:
        warm_cache = None
        for kind in a.runs.split(","):
            if kind not in GOALS:
                sys.exit(f"--runs: expected cold, warm or no-reuse, got '{kind}'")
            walls, cpus, last = [], [], None
            for k in range(a.repeat):
                out = os.path.join(tmp, f"{kind}-{k}")
                if kind == "cold":
                    cache = tempfile.mkdtemp(prefix="cache-", dir=tmp)
                    warm_cache = cache
                else:
                    cache = warm_cache
                extra = ["--no-reuse"] if kind == "no-reuse" else []
                wall, cpu, last = run(binary, out, cache, extra)
                walls.append(wall)
                cpus.append(cpu)
            rows[kind] = (walls, cpus, last)
    load1 = os.getloadavg()[0]
    print(f"shadecheck validate, built-in suite, {a.repeat} runs each; "
          f"load average {load0:.2f} before, {load1:.2f} after")
    print(f"{'run':<10} {'median s':>9} {'fastest s':>10} {'CPU s':>7} {'goal s':>7}  "
          "time per renderer (last run)")
    for kind, (walls, cpus, last) in rows.items():
        goal = GOALS[kind]
        per = ", ".join(
            f"{r.get('label', r['name'])} {r.get('seconds', 0):.1f} s"
            + (f" ({r['processes']} proc)" if r.get("processes") else "")
            for r in last["renderers"] if "seconds" in r)
        reused = last["run"].get("reused")
        if reused:
            per += f"; {reused} items reused"
        print(f"{kind:<10} {statistics.median(walls):>9.2f} {min(walls):>10.2f} "
              f"{statistics.median(cpus):>7.1f} {('<= %g' % goal) if goal else '':>7}  {per}")


if __name__ == "__main__":
    main()
