#!/usr/bin/env python3
"""Checks that the repository stands alone: no file points at a file outside it.

Usage: scripts/check-no-outside-refs.py [ROOT]   (default: the repository root)

Fails (exit 1, one line per finding) when a file
  - names a path beside or above the checkout: the shared folders of the
    machine it was written on (OUTSIDE below), or
  - names a design note of that machine that is not in the repository
    (DESIGN_NOTES below), or
  - in Markdown, links to a relative path that does not exist in the
    repository or that leaves it.
The files are git's tracked files when ROOT is a git checkout, else every
file under ROOT outside build folders.
"""

import os
import re
import subprocess
import sys

# Written so that this file does not match itself.
OUTSIDE = [
    re.compile(r"\.\./" + "shared"),
    re.compile(r"(?<![\w.-])" + "shared/" + r"(design|seed|data)\b"),
    re.compile(r"/" + "work/"),
]
DESIGN_NOTES = ["SEMANTICS" + ".md", "ARCHITECTURE" + ".md", "STYLE" + ".md"]
LINK = re.compile(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True, capture_output=True).stdout
        files = [f for f in out.decode().split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if not (x.startswith("build") or x in (".git", ".cache", "__pycache__"))]
        files += [os.path.relpath(os.path.join(d, n), root) for n in names]
    return sorted(files)


def main():
    root = os.path.realpath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    files = tracked_files(root)
    if not files:
        print(f"no files under {root}")
        return 2
    basenames = {os.path.basename(f) for f in files}
    notes = [n for n in DESIGN_NOTES if n not in basenames]
    findings = []
    for rel in files:
        path = os.path.join(root, rel)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError:
            continue
        if b"\0" in data:
            continue  # binary
        text = data.decode("utf-8", errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            if any(pat.search(line) for pat in OUTSIDE):
                findings.append(f"{rel}:{n}: points outside the repository: {line.strip()[:120]}")
            for note in notes:
                if note in line:
                    findings.append(f"{rel}:{n}: names {note}, which is not in the repository")
            if rel.endswith(".md"):
                for target in LINK.findall(line):
                    target = target.split("#", 1)[0]
                    if not target or re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("/"):
                        continue
                    dest = os.path.realpath(os.path.join(os.path.dirname(path), target))
                    if not (dest == root or dest.startswith(root + os.sep)):
                        findings.append(f"{rel}:{n}: links outside the repository: {target}")
                    elif not os.path.exists(dest):
                        findings.append(f"{rel}:{n}: links to a missing file: {target}")
    for f in findings:
        print(f)
    print(f"checked {len(files)} files: {len(findings)} references outside the repository")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
