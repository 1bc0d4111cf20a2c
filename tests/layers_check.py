#!/usr/bin/env python3
"""The layers depend one way (README, "Layout"): core <- kernels <- fluid,
drivers (core knows no law, fluid no contact, kernels no fluid and no
driver), the laws in kernels/laws/ are pure functions that include nothing
but core/ and other laws, and nothing below drivers/ reads or writes files.

usage: layers_check.py SOURCE_DIR
"""
import os
import re
import sys

# Folder of a file -> the folders its #include "..." lines may name.
ALLOWED = {
    "core": ("core/",),
    "kernels/laws": ("core/", "kernels/laws/"),
    "kernels": ("core/", "kernels/"),
    "fluid": ("core/", "fluid/"),
    "drivers": ("core/", "kernels/", "fluid/", "drivers/"),
}
# Reading or writing files, or printing (formatting into a buffer, snprintf, is no I/O).
FILE_IO = re.compile(r"#include <fstream>|\bstd::[io]?fstream\b|\bf?open\s*\(|\bH5F[a-z_]+\s*\(|"
                     r"\b(f?printf|puts|fputs|fwrite)\s*\(|\bstd::(cout|cerr|clog)\b")


def layer_of(path):
    for layer in sorted(ALLOWED, key=len, reverse=True):
        if path.startswith(layer + "/"):
            return layer
    return None


def main():
    root = sys.argv[1]
    problems, files = [], 0
    for top in ("core", "kernels", "fluid", "drivers"):
        for folder, _, names in os.walk(os.path.join(root, top)):
            for name in names:
                if not name.endswith((".hpp", ".cpp", ".in")):
                    continue
                rel = os.path.relpath(os.path.join(folder, name), root).replace(os.sep, "/")
                layer = layer_of(rel)
                files += 1
                text = open(os.path.join(root, rel), encoding="utf-8").read()
                for n, line in enumerate(text.splitlines(), 1):
                    m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
                    if m and "/" in m.group(1) and not m.group(1).startswith(ALLOWED[layer]):
                        problems.append(f"{rel}:{n}: {layer} includes {m.group(1)}")
                if layer != "drivers":
                    for n, line in enumerate(text.splitlines(), 1):
                        if FILE_IO.search(line.split("//")[0]):
                            problems.append(f"{rel}:{n}: file input or output below drivers/: {line.strip()}")
    print(f"{files} files of core/, kernels/, fluid/ and drivers/ checked")
    for p in problems:
        print("FAIL:", p)
    sys.exit(1 if problems or files < 50 else 0)


if __name__ == "__main__":
    main()
