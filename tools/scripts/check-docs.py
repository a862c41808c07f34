#!/usr/bin/env python3
"""Checks that the documents keep their promises about the tree:

- docs/architecture.md's "Layout" section names every file of every folder of the source
  tree and no file that does not exist (the fuzz corpus and the decision records aside);
- its "Environment" table lists exactly the variables of src/core/settings.h;
- no document speaks of issues or work steps ("Issue 12", "step 3"): they describe the
  project, not its history.

    python3 tools/scripts/check-docs.py SOURCE_DIR

Files are those git tracks when SOURCE_DIR is a git checkout, else those on disk outside
build folders. Exit 1 with one line per problem."""
import os
import re
import subprocess
import sys

EXEMPT_FOLDERS = ("tests/fuzz/corpus", "docs/decisions")


def tree_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True,
                             check=True).stdout.split("\n")
        files = [f for f in out if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for folder, dirs, names in os.walk(root):
        rel = os.path.relpath(folder, root)
        dirs[:] = [d for d in dirs if not (d.startswith("build") or d.startswith(".git") or
                                           d in ("__pycache__",) or d.endswith(".egg-info"))]
        for n in names:
            files.append(n if rel == "." else f"{rel}/{n}")
    return files


def section(text, title):
    m = re.search(r"^## " + re.escape(title) + r"\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    return m.group(1) if m else ""


def main(root):
    problems = []
    arch = open(os.path.join(root, "docs", "architecture.md")).read()
    layout = section(arch, "Layout")
    named = {}
    for bullet in re.split(r"\n(?=- `)", layout):
        tokens = re.findall(r"`([^`]+)`", bullet)
        if not bullet.startswith("- `") or not tokens or not tokens[0].endswith("/"):
            continue
        folder = tokens[0].strip("/")
        names = {t for t in tokens[1:] if "/" not in t and " " not in t and
                 (re.search(r"\.[A-Za-z0-9_-]+$", t) or t in ("run", "LICENSE"))}
        named.setdefault(folder, set()).update(names)
    actual = {}
    for f in tree_files(root):
        if any(f == e or f.startswith(e + "/") for e in EXEMPT_FOLDERS):
            continue
        folder, _, name = f.rpartition("/")
        actual.setdefault(folder, set()).add(name)
    for folder in sorted(set(actual) | set(named)):
        have, listed = actual.get(folder, set()), named.get(folder, set())
        if folder not in named:
            problems.append(f"Layout has no entry for the folder {folder or '/'}/ "
                            f"({', '.join(sorted(have))})")
            continue
        for name in sorted(have - listed):
            problems.append(f"Layout does not name {folder + '/' if folder else ''}{name}")
        for name in sorted(listed - have):
            problems.append(f"Layout names {folder + '/' if folder else ''}{name}, which does not exist")

    settings = open(os.path.join(root, "src", "core", "settings.h")).read()
    variables = set(re.findall(r'X\([A-Z_0-9]+, "(CAMPROJ_[A-Z_0-9]+)"', settings))
    table = set(re.findall(r"^\| `(CAMPROJ_[A-Z_0-9]+)`", section(arch, "Rules"), re.M))
    for v in sorted(variables - table):
        problems.append(f"the Environment table does not list {v} (src/core/settings.h)")
    for v in sorted(table - variables):
        problems.append(f"the Environment table lists {v}, which src/core/settings.h does not read")

    docs = ["README.md", "docs/architecture.md", "docs/benchmarks.md"]
    decisions = os.path.join(root, "docs", "decisions")
    docs += [f"docs/decisions/{n}" for n in sorted(os.listdir(decisions)) if n.endswith(".md")]
    for doc in docs:
        path = os.path.join(root, doc)
        if not os.path.exists(path):
            problems.append(f"{doc} is missing")
            continue
        for number, line in enumerate(open(path), 1):
            if re.search(r"\b[Ii]ssues? \d+|\b[Ss]tep \d+\b|\bfirst step\b|\bsecond step\b", line):
                problems.append(f"{doc}:{number}: speaks of issues or steps: {line.strip()[:80]}")
    for p in problems:
        print("check-docs:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    sys.exit(main(sys.argv[1]))
