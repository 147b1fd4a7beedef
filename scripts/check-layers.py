#!/usr/bin/env python3
"""The library's layers and the direction of their dependencies, checked from the includes.

src/ has one folder per layer; a layer may include headers of its own layer and of the layers
before it in LAYERS, never of a later one. A public header (include/geardyn/NAME.hpp) belongs to the
layer of its implementation (src/LAYER/NAME.cpp), except those named in PUBLIC. A result type sits
with the solvers that produce it (response.hpp), and so ranks below the analyses that read it.

The includes that still cross a layer the wrong way are listed in KNOWN (each one to untie, issue
#31); the check fails on any other, and on an entry of KNOWN that no longer occurs (remove it).
Usage: python3 scripts/check-layers.py [--list]   (from the source tree's top; --list prints all)
"""
import os
import re
import sys

LAYERS = ["support", "model", "laws", "modal", "solvers", "analysis", "report"]
PUBLIC = {"error": "support", "geardyn": "report", "response": "solvers"}
KNOWN = {
    # the damping models of damping.hpp are built on the undamped modes
    ("src/model/damping.cpp", "geardyn/modal.hpp"),
}


def layer_of_path(path):
    parts = path.split(os.sep)
    return parts[1] if parts[0] == "src" and len(parts) > 2 else None


def header_layers(root):
    layers = dict(PUBLIC)
    for dirpath, _, files in os.walk(os.path.join(root, "src")):
        for f in files:
            name, ext = os.path.splitext(f)
            if ext == ".cpp" and os.path.exists(os.path.join(root, "include", "geardyn", name + ".hpp")):
                layers.setdefault(name, layer_of_path(os.path.relpath(os.path.join(dirpath, f), root)))
    return layers


def sources(root, public):
    """(path, layer) of every file of the library: src/LAYER/… and the public headers."""
    for dirpath, _, files in sorted(os.walk(os.path.join(root, "src"))):
        for f in sorted(files):
            path = os.path.relpath(os.path.join(dirpath, f), root)
            yield path, layer_of_path(path)
    for f in sorted(os.listdir(os.path.join(root, "include", "geardyn"))):
        yield os.path.join("include", "geardyn", f), public.get(os.path.splitext(f)[0])


def violations(root):
    public = header_layers(root)
    found = []
    for path, mine in sources(root, public):
        if mine is None:
            continue
        for n, line in enumerate(open(os.path.join(root, path), encoding="utf-8"), 1):
            m = re.match(r'\s*#include "([^"]+)"', line)
            if not m:
                continue
            inc = m.group(1)
            if inc.startswith("geardyn/"):
                theirs = public.get(os.path.splitext(os.path.basename(inc))[0])
            else:
                theirs = inc.split("/")[0] if "/" in inc else mine
            if theirs in LAYERS and LAYERS.index(theirs) > LAYERS.index(mine):
                found.append((path, inc, mine, theirs, n))
    return found


def main():
    root = os.getcwd()
    found = violations(root)
    pairs = {(p, i) for p, i, *_ in found}
    if "--list" in sys.argv:
        for p, i, mine, theirs, n in found:
            print(f"{p}:{n}: {mine} includes {i} ({theirs})")
    new = sorted(pairs - KNOWN)
    gone = sorted(KNOWN - pairs)
    for p, i in new:
        print(f"check-layers: {p} includes {i}, a later layer's header (see the docstring)", file=sys.stderr)
    for p, i in gone:
        print(f"check-layers: {p} no longer includes {i}: remove it from KNOWN", file=sys.stderr)
    print(f"check-layers: {len(found)} includes cross a layer the wrong way ({len(KNOWN)} known knots), "
          f"{len(new)} new, {len(gone)} untied", file=sys.stderr)
    return 1 if new or gone else 0


if __name__ == "__main__":
    sys.exit(main())
