#!/usr/bin/env python3
"""The layers of shadecheck (docs/design.md), checked on every #include.

Each library folder may include only itself, the folders listed for it, and
system or third-party headers. CMake's link graph enforces the same order
for symbols; this check keeps headers honest too (a header-only include
would otherwise cross a layer without a link). Exit 1 names every include
that crosses a layer.
"""
import pathlib
import re
import sys

ALLOWED = {
    "util": set(),
    "scene": {"util"},
    "renderer": {"scene", "util"},
    "compare": {"util"},
    "exporters": {"scene", "util"},
    "reference": {"exporters", "scene", "util"},
    "validate": {"reference", "exporters", "renderer", "compare", "scene", "util"},
    "cli": {"validate", "reference", "exporters", "renderer", "compare", "scene", "util"},
}
# Single headers another layer may use: the illumination equation is
# header-only (CMake target shadecheck::illumination, which links scene only),
# so that the exporters evaluate the renderer's own formulas without linking
# the renderer. Such a header may itself include only what its users may.
SHARED_HEADERS = {"renderer/illumination.h": {"exporters"}}
INCLUDE = re.compile(r'^\s*#\s*include\s+"(([^"/]+)/[^"]*)"')


def main(root: pathlib.Path) -> int:
    bad = []
    checked = 0
    for layer, allowed in ALLOWED.items():
        for f in sorted((root / layer).rglob("*")):
            if f.suffix not in (".h", ".cpp"):
                continue
            for n, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                checked += 1
                header, target = m.group(1), m.group(2)
                if layer in SHARED_HEADERS.get(header, ()):
                    continue
                rel = str(f.relative_to(root))
                if rel in SHARED_HEADERS and header not in SHARED_HEADERS and any(
                        target not in ALLOWED[user] | {user} for user in SHARED_HEADERS[rel]):
                    bad.append(f"{rel}:{n}: {rel} is shared with "
                               f"{', '.join(sorted(SHARED_HEADERS[rel]))} and may not include {target}/")
                    continue
                if target != layer and target in ALLOWED and target not in allowed:
                    bad.append(f"{f.relative_to(root)}:{n}: {layer}/ may not include {target}/ "
                               f"(allowed: {', '.join(sorted(allowed)) or 'nothing'})")
    for b in bad:
        print(b)
    print(f"check_layers: {checked} project includes checked, {len(bad)} cross a layer")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")))
