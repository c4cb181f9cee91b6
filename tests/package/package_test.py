#!/usr/bin/env python3
"""shadecheck installed and used from another project (issue 16, parts 3 and 4).

    python3 tests/package/package_test.py --build BUILD_DIR --source SOURCE_DIR
        [--cmake CMAKE] [--ctest CTEST] [--generator GENERATOR] [--keep]

1. `cmake --install BUILD --prefix P` (P in a temporary folder) installs the
   command, the GL worker, the OpenImageIO plugin, the built-in suite, the
   docs and the CMake package.
2. The installed tree is relocatable and runs its own parts: a copy of P
   lists its own scenes (a scene renamed in the copy is listed renamed), loads
   its own plugin, runs its own GL worker; a missing suite folder is an error
   naming the folder and --scenes-dir. The same for a copy of the build
   tree's layout (build/shadecheck beside build/share/shadecheck/scenes).
3. A scratch project does find_package(shadecheck) and
   shadecheck_add_validation() twice, with a renderer that renders the scene
   it is given (its test passes) and one that renders a modified scene (its
   test fails, exit 2, printing "report: .../index.html", a report that
   exists and says FAILURE); with examples/minimal-renderer in the tree, it
   also builds that renderer and validates it as it is (passes) and with a
   planted mistake (fails). Bad arguments to shadecheck_add_validation are
   refused at configure time, saying why.

Exit 0: all of it holds; 1: something does not (every problem is printed);
77 (ctest's SKIP_RETURN_CODE): step 3's tests cannot run because this build's
validate has no --renderer yet (printed). Python 3 standard library only.
"""

import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

PROBLEMS = []


def problem(text):
    PROBLEMS.append(text)
    print(f"package_test: FAIL: {text}", flush=True)


def check(condition, text):
    if not condition:
        problem(text)
    return condition


def run(cmd, cwd=None, env=None, timeout=600):
    shown = " ".join(cmd)
    print(f"package_test: $ {shown}", flush=True)
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    return r


def tail(text, n=30):
    return "\n".join(text.rstrip().splitlines()[-n:])


def one(pattern):
    found = sorted(glob.glob(pattern))
    return found[0] if len(found) == 1 else None


def installed_parts(prefix):
    """The installed files every user relies on; a missing one is a problem."""
    parts = {
        "command": os.path.join(prefix, "bin", "shadecheck"),
        "GL worker": os.path.join(prefix, "bin", "shadecheck-gl-worker"),
        "watchdog": os.path.join(prefix, "bin", "shadecheck-watchdog"),
        "plugin": one(os.path.join(prefix, "lib*", "shadecheck", "libshadecheck_oiio.so")),
        "a built-in scene": os.path.join(prefix, "share", "shadecheck", "scenes", "phong-m1.json"),
        "an atlas scene": os.path.join(prefix, "share", "shadecheck", "scenes", "atlas",
                                       "mach-bands.json"),
        "README": os.path.join(prefix, "share", "doc", "shadecheck", "README.md"),
        "docs/cli.md": os.path.join(prefix, "share", "doc", "shadecheck", "cli.md"),
        "shadecheckConfig.cmake": one(os.path.join(prefix, "lib*", "cmake", "shadecheck",
                                                   "shadecheckConfig.cmake")),
        "shadecheckConfigVersion.cmake": one(os.path.join(prefix, "lib*", "cmake", "shadecheck",
                                                          "shadecheckConfigVersion.cmake")),
    }
    for what, path in parts.items():
        check(path is not None and os.path.isfile(path),
              f"cmake --install: expected {what} in {prefix}, found {path or 'none'}")
    return parts


def rename_scene(scenes, stem, new_name):
    path = os.path.join(scenes, stem + ".json")
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    doc["name"] = new_name
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=2)
    return path


def check_own_suite(binary, scenes, label, foreign):
    """`validate --list` of `binary` lists `scenes` (with phong-m1 renamed in
    it), none of the `foreign` trees', and a missing `scenes` is an error
    naming it and --scenes-dir."""
    path = rename_scene(scenes, "phong-m1", "phong-m1-" + label)
    r = run([binary, "validate", "--list"])
    check(r.returncode == 0, f"{label}: validate --list exit {r.returncode}: {tail(r.stderr)}")
    check(f"scene phong-m1-{label} ({path})\n" in r.stdout,
          f"{label}: validate --list: expected its own renamed scene 'scene phong-m1-{label} "
          f"({path})', found:\n{tail(r.stdout, 5)}")
    for tree in foreign:
        check(tree not in r.stdout,
              f"{label}: validate --list names a file of {tree}, not of its own tree")
    away = scenes + ".away"
    os.rename(scenes, away)
    try:
        r = run([binary, "validate", "--list"])
        check(r.returncode == 1, f"{label}: without its suite: expected exit 1, got {r.returncode}")
        check(scenes in r.stderr and "--scenes-dir" in r.stderr,
              f"{label}: without its suite: expected an error naming {scenes} and --scenes-dir, "
              f"found: {tail(r.stderr)}")
        # Its own scenes still run without the built-in suite.
        own = os.path.join(os.path.dirname(scenes), "own")
        os.makedirs(own)
        shutil.copy(os.path.join(away, "ambient-only.json"), own)
        r = run([binary, "validate", "--list", "--scenes-dir", own])
        check(r.returncode == 0 and r.stdout.startswith("scene ambient-only ("),
              f"{label}: --scenes-dir without a built-in suite: exit {r.returncode}: "
              f"{r.stdout}{tail(r.stderr)}")
        shutil.rmtree(own)
    finally:
        os.rename(away, scenes)


def check_installed_tree(prefix, moved, build, source, scratch):
    shutil.copytree(prefix, moved, symlinks=True)
    check_own_suite(os.path.join(moved, "bin", "shadecheck"),
                    os.path.join(moved, "share", "shadecheck", "scenes"), "moved",
                    [prefix + "/", build + "/", source + "/"])
    binary = os.path.join(moved, "bin", "shadecheck")
    scene = os.path.join(moved, "share", "shadecheck", "scenes", "lambert-sphere.json")

    # The plugin: a TIFF goes through OpenImageIO, loaded from the copy's lib/.
    plugin = one(os.path.join(moved, "lib*", "shadecheck", "libshadecheck_oiio.so"))
    env = dict(os.environ, LD_DEBUG="libs")
    r = run([binary, "render", scene, "-o", os.path.join(scratch, "x.tif")], env=env)
    check(r.returncode == 0, f"moved: render to TIFF: exit {r.returncode}: {tail(r.stderr, 5)}")
    check(plugin is not None and f"calling init: {plugin}\n" in r.stderr,
          f"moved: render to TIFF: expected the plugin {plugin} to be loaded (LD_DEBUG=libs)")

    # The GL worker: the copy's own, found beside the command. A stand-in that
    # fails says which one ran; the real one answers.
    worker = os.path.join(moved, "bin", "shadecheck-gl-worker")
    r = run([binary, "version", "--renderers"])
    gl = [line for line in r.stdout.splitlines() if "GL" in line and "not usable" not in line]
    check(r.returncode == 0 and gl and "Mesa" in gl[0],
          f"moved: version --renderers: expected the GL worker's Mesa version, found "
          f"{r.stdout}{tail(r.stderr, 5)}")
    os.rename(worker, worker + ".real")
    try:
        with open(worker, "w", encoding="utf-8") as f:
            f.write("#!/bin/sh\necho 'the moved tree stand-in worker ran' >&2\nexit 3\n")
        os.chmod(worker, 0o755)
        r = run([binary, "version", "--renderers"])
        check("the moved tree stand-in worker ran" in r.stdout + r.stderr,
              f"moved: version --renderers did not run the copy's GL worker {worker}: "
              f"{r.stdout}{tail(r.stderr, 5)}")
    finally:
        os.remove(worker)
        os.rename(worker + ".real", worker)


def check_build_tree_copy(build, source, copy):
    """build/shadecheck with build/share/shadecheck/scenes, copied elsewhere."""
    os.makedirs(copy)
    shutil.copy2(os.path.join(build, "shadecheck"), copy)
    shutil.copytree(os.path.join(build, "share"), os.path.join(copy, "share"), symlinks=True)
    check_own_suite(os.path.join(copy, "shadecheck"),
                    os.path.join(copy, "share", "shadecheck", "scenes"), "copied",
                    [build + "/", source + "/"])


SCRATCH_PROJECT = """\
cmake_minimum_required(VERSION 3.25)
project(scratch_renderer_ci NONE)
enable_testing()
find_package(shadecheck 0.1 REQUIRED)
message(STATUS "shadecheck found in ${shadecheck_DIR}")
# A "renderer": shadecheck's own ray tracer, given the scene validate passes.
shadecheck_add_validation(NAME right
  RENDERER "$<TARGET_FILE:shadecheck::shadecheck> render --method raytrace {scene} -o {out}"
  SCENES scene.json)
# A wrong one: it renders a scene of its own (another diffuse colour).
shadecheck_add_validation(NAME wrong
  RENDERER "$<TARGET_FILE:shadecheck::shadecheck> render --method raytrace ${CMAKE_CURRENT_SOURCE_DIR}/modified.json -o {out}"
  RENDERER_NAME mine
  SCENES scene.json)
"""


# With examples/minimal-renderer in the source tree (a renderer that links no
# shadecheck library), the scratch project also builds it as a subproject and
# validates it: as it is (passes) and with a planted mistake (fails).
MINIMAL_RENDERER = """enable_language(CXX)
add_subdirectory("{example}" minimal-renderer)
shadecheck_add_validation(NAME minimal-right
  RENDERER "$<TARGET_FILE:minimal-renderer> {{scene}} {{out}}"
  FIDELITY "{example}/fidelity.json"
  SCENES_DIR scenes)
shadecheck_add_validation(NAME minimal-planted
  RENDERER "$<TARGET_FILE:minimal-renderer> --plant specular-double {{scene}} {{out}}"
  RENDERER_NAME minimal
  FIDELITY "{example}/fidelity.json"
  SCENES_DIR scenes)
"""


def small_scene(source, stem, name, path):
    with open(os.path.join(source, "scenes", stem + ".json"), encoding="utf-8") as f:
        scene = json.load(f)
    scene["name"] = name
    scene["image"] = {"width": 40, "height": 32}
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        json.dump(scene, f, indent=2)
    return scene


def write_scratch_project(project, source):
    """The scratch project; whether it builds the minimal renderer too."""
    os.makedirs(project)
    example = os.path.join(source, "examples", "minimal-renderer")
    minimal = os.path.isfile(os.path.join(example, "CMakeLists.txt"))
    with open(os.path.join(project, "CMakeLists.txt"), "w", encoding="utf-8") as f:
        f.write(SCRATCH_PROJECT)
        if minimal:
            f.write(MINIMAL_RENDERER.format(example=example))
    scene = small_scene(source, "lambert-sphere", "scratch-sphere",
                        os.path.join(project, "scene.json"))
    scene["materials"]["matte"]["diffuse_color"] = [0.9, 0.6, 0.9]
    with open(os.path.join(project, "modified.json"), "w", encoding="utf-8") as f:
        json.dump(scene, f, indent=2)
    # SCENES_DIR: two scenes with highlights (the planted mistake doubles them).
    for stem in ("phong-m3", "specular-coloured"):
        small_scene(source, stem, "scratch-" + stem,
                    os.path.join(project, "scenes", stem + ".json"))
    return minimal


REFUSED = [
    ('shadecheck_add_validation(NAME x RENDERER "r {out}" REFERENCES native cycles)',
     "REFERENCES cycles: expected native, povray, blender or gl"),
    ("shadecheck_add_validation(NAME x)", "expected RENDERER"),
    ('shadecheck_add_validation(RENDERER "r {out}")', "expected NAME"),
    ('shadecheck_add_validation(NAME x RENDERER "r {out}" SCENE a.json)',
     "unexpected arguments: SCENE"),
]


def check_refusals(prefix, tmp, args):
    """shadecheck_add_validation refuses bad arguments at configure time."""
    for k, (call, expected) in enumerate(REFUSED):
        project = os.path.join(tmp, f"refused-{k}")
        os.makedirs(project)
        with open(os.path.join(project, "CMakeLists.txt"), "w", encoding="utf-8") as f:
            f.write("cmake_minimum_required(VERSION 3.25)\nproject(refused NONE)\n"
                    f"enable_testing()\nfind_package(shadecheck REQUIRED)\n{call}\n")
        r = run([args.cmake, "-S", project, "-B", os.path.join(project, "build"),
                 f"-DCMAKE_PREFIX_PATH={prefix}"])
        text = " ".join((r.stdout + r.stderr).split())
        check(r.returncode != 0 and expected in text,
              f"{call}: expected configure to fail saying '{expected}', got exit "
              f"{r.returncode}: {tail(r.stderr, 8)}")


def check_failed_test(build, name, renderer, args):
    """ctest -R NAME fails, prints the report's path, and the report says
    FAILURE for the comparison of `renderer` with native raytrace."""
    report = os.path.join(build, "shadecheck", name, "index.html")
    r = run([args.ctest, "--output-on-failure", "-R", f"^{name}$"], cwd=build)
    print(tail(r.stdout, 12))
    check(r.returncode != 0, f"scratch project: the test {name} passed")
    check(f"report: {report}" in r.stdout,
          f"scratch project: {name}: expected 'report: {report}' in ctest's output")
    check(os.path.isfile(report), f"scratch project: expected the report {report}")
    results = os.path.join(build, "shadecheck", name, "results.json")
    if check(os.path.isfile(results), f"scratch project: expected {results}"):
        with open(results, encoding="utf-8") as f:
            doc = json.load(f)
        verdicts = [s.get("verdict") for s in doc.get("scenes", [])]
        check(verdicts and "FAILURE" in verdicts and "ERROR" not in verdicts,
              f"scratch project: {name}: expected FAILURE (no ERROR), found {verdicts}")
        subject = [c.get("verdict") for s in doc.get("scenes", [])
                   for c in s.get("comparisons", []) if c.get("id") == f"native.raytrace--{renderer}"]
        check(subject and all(v == "FAILURE" for v in subject),
              f"scratch project: {name}: expected native.raytrace--{renderer} to be FAILURE in "
              f"every scene, found {subject}")


def check_scratch_project(prefix, project, build, args, minimal):
    r = run([args.cmake, "-S", project, "-B", build, "-G", args.generator,
             f"-DCMAKE_PREFIX_PATH={prefix}"])
    if not check(r.returncode == 0, f"scratch project: configure: {tail(r.stdout + r.stderr)}"):
        return
    check(f"shadecheck found in {prefix}/" in r.stdout,
          f"scratch project: expected find_package(shadecheck) from {prefix}: {tail(r.stdout)}")
    r = run([args.cmake, "--build", build])
    if not check(r.returncode == 0, f"scratch project: build: {tail(r.stdout + r.stderr)}"):
        return
    help_text = run([os.path.join(prefix, "bin", "shadecheck"), "validate", "--help"]).stdout
    if not re.search(r"--renderer(?![s\w-])", help_text):
        print("package_test: SKIPPED the scratch project's tests: this build's validate has no "
              "--renderer option yet (the renderer protocol); install, relocation "
              "and find_package were checked", flush=True)
        return "skip"
    passing = ["right"] + (["minimal-right"] if minimal else [])
    for name in passing:
        r = run([args.ctest, "--output-on-failure", "-R", f"^{name}$"], cwd=build)
        check(r.returncode == 0,
              f"scratch project: the test {name}: expected a pass, got exit {r.returncode}: "
              f"{tail(r.stdout)}")
    for name, renderer in [("wrong", "mine")] + ([("minimal-planted", "minimal")] if minimal else []):
        check_failed_test(build, name, renderer, args)
    if not minimal:
        print("package_test: (no examples/minimal-renderer in this tree: the scratch project "
              "validates `shadecheck render` as its renderer only)")
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--cmake", default="cmake")
    ap.add_argument("--ctest", default="ctest")
    ap.add_argument("--generator", default="Ninja")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args()
    build, source = os.path.realpath(args.build), os.path.realpath(args.source)
    tmp = os.path.realpath(tempfile.mkdtemp(prefix="shadecheck-package-"))
    prefix = os.path.join(tmp, "prefix")
    outcome = None
    try:
        r = run([args.cmake, "--install", build, "--prefix", prefix])
        if not check(r.returncode == 0,
                     f"cmake --install {build} --prefix {prefix}: exit {r.returncode} (build "
                     f"every installed target first: shadecheck, shadecheck-gl-worker, "
                     f"shadecheck-watchdog, shadecheck_oiio): {tail(r.stdout + r.stderr)}"):
            return 1
        installed_parts(prefix)
        if not PROBLEMS:
            check_installed_tree(prefix, os.path.join(tmp, "moved"), build, source, tmp)
            check_build_tree_copy(build, source, os.path.join(tmp, "build-copy"))
            check_refusals(prefix, tmp, args)
            project = os.path.join(tmp, "project")
            minimal = write_scratch_project(project, source)
            outcome = check_scratch_project(prefix, project, os.path.join(tmp, "project-build"),
                                            args, minimal)
    finally:
        if PROBLEMS or args.keep:
            print(f"package_test: kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    if PROBLEMS:
        print(f"package_test: {len(PROBLEMS)} problems")
        return 1
    if outcome == "skip":
        return 77
    print("package_test: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
