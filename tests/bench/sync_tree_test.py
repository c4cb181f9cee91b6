#!/usr/bin/env python3
"""bench/mutation_score.py's scratch copy: a file an interrupted run left
mutated comes back with the source's bytes and a time newer than anything
built from the mutant, so the next build recompiles it (with the source's
older time kept, ninja kept the mutant's objects and the next baseline
failed: stop 17). An unchanged file keeps its time, so builds stay
incremental. Exit 1 on a failed check."""
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
spec = importlib.util.spec_from_file_location("mutation_score", ROOT / "bench" / "mutation_score.py")
ms = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ms)


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        src, dest = Path(tmp, "src"), Path(tmp, "dest")
        src.mkdir()
        for name, text in (("a.h", "int a = 1;\n"), ("b.h", "int b = 2;\n")):
            (src / name).write_text(text)
        env = dict(os.environ, GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t",
                   GIT_COMMITTER_EMAIL="t@t")
        for cmd in (["git", "init", "-q"], ["git", "add", "-A"], ["git", "commit", "-q", "-m", "s"]):
            subprocess.run(cmd, cwd=src, check=True, env=env)
        old = time.time() - 3600
        for name in ("a.h", "b.h"):
            os.utime(src / name, (old, old))
        os.environ.update(env)
        ms.sync_tree(str(src), str(dest))
        # An interrupted run: a.h left mutated, and objects built after it.
        (dest / "a.h").write_text("int a = -1;\n")
        built = time.time()
        b_time = (dest / "b.h").stat().st_mtime
        time.sleep(0.05)
        ms.sync_tree(str(src), str(dest))
        if (dest / "a.h").read_text() != "int a = 1;\n":
            failures.append("a.h: not restored to the source's bytes")
        if not (dest / "a.h").stat().st_mtime > built:
            failures.append("a.h: restored with a time older than the mutant's objects "
                            f"({(dest / 'a.h').stat().st_mtime:.0f} <= {built:.0f})")
        if (dest / "b.h").stat().st_mtime != b_time:
            failures.append("b.h: unchanged, yet its time changed (the build would not be incremental)")
    for f in failures:
        print("FAILED:", f)
    print("sync_tree:", "ok" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
