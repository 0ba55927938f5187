#!/usr/bin/env python3
"""Every random draw of the tool goes through the project's own generator
(models/rng.hpp: xoshiro256** with its own unit() and below()), so that the
same seed gives the same trace with any compiler and standard library.

Usage: check-one-generator.py ROOT
Scans the C++ sources of the tool under ROOT (not tests/, not build trees)
for the standard library's engines and distributions, rand() and
random_device. Exit 0 when there are none, 1 listing each offending line as
FILE:LINE, 2 on bad usage.
"""

import os
import re
import sys

PATTERN = re.compile(
    r"\bstd::(mt19937(_64)?|minstd_rand0?|ranlux\w*|knuth_b|default_random_engine|random_device|"
    r"\w+_distribution|shuffle|random_shuffle)\b|\b(s?rand|drand48|random)\s*\(\s*\)|#\s*include\s*<random>"
)
SOURCE_DIRS = ("models", "synth", "verify", "runtime", "cli", "render", "floorplan", "python", "bench")


def offenders(root):
    found = []
    for top in SOURCE_DIRS:
        base = os.path.join(root, top)
        for folder, dirs, files in os.walk(base):
            dirs[:] = sorted(d for d in dirs if not d.startswith("build"))
            for name in sorted(files):
                if not name.endswith((".cpp", ".hpp", ".h", ".cc")):
                    continue
                path = os.path.join(folder, name)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        if PATTERN.search(line.split("//", 1)[0]):
                            found.append(f"{os.path.relpath(path, root)}:{number}")
    return found


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print(__doc__, file=sys.stderr)
        return 2
    found = offenders(argv[1])
    for f in found:
        print(f"{f}: a random draw outside models/rng.hpp")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
