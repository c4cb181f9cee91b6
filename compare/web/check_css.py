#!/usr/bin/python3
"""A minimal CSS check (ctest web.lint) with Debian's python3-cssutils.

Fails on any syntax error, on a property name that cssutils does not know
and that is not in MODERN below (a typo such as "colr" fails), and on a value
that cssutils's profiles reject for a property not in MODERN_VALUES (its
profiles stop at CSS 2.1 and a few CSS 3 modules). Usage: check_css.py FILE...
"""
import logging
import re
import sys

import cssutils

# Properties newer than cssutils's profiles, used by the pages on purpose.
MODERN = {"flex-wrap", "gap", "overflow-wrap", "user-select", "transform-origin",
          "image-rendering"}
# Properties whose newer values (flex, grab, conic gradients) the profiles reject.
MODERN_VALUES = {"display", "cursor", "background"}


class Collect(logging.Handler):
    def __init__(self):
        super().__init__()
        self.records = []

    def emit(self, record):
        self.records.append(record)


def problems(path):
    handler = Collect()
    log = logging.getLogger("shadecheck.css")
    log.handlers = [handler]
    log.setLevel(logging.INFO)
    cssutils.log.setLog(log)
    sheet = cssutils.parseFile(path, validate=True)
    found = []
    for r in handler.records:
        text = r.getMessage()
        prop = re.search(r"\[(\d+:\d+): ([-\w]+)\]$", text)
        name = prop.group(2) if prop else ""
        if "Unknown Property name" in text:
            if name not in MODERN:
                found.append(text)
        elif "Invalid value" in text:
            if name not in MODERN_VALUES:
                found.append(text)
        elif r.levelno >= logging.ERROR:
            found.append(text)
    if len(sheet.cssRules) == 0:
        found.append("expected at least one rule, found none")
    return found


def main(paths):
    bad = 0
    for path in paths:
        found = problems(path)
        print(f"{path}: {'ok' if not found else f'{len(found)} problems'}")
        for text in found:
            print(f"  {path}: {text}")
        bad += len(found)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
