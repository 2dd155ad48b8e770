#!/usr/bin/env python3
"""Check that the build without default features shares the default build's dependencies.

Usage: feature_unification.py [WORKSPACE]   (default: the folder above this script)

`scripts/test.sh` builds the `oodwatch` binary twice: without its default features
(no pyo3, no Rerun) and with them, tests included. Cargo compiles a dependency once
per set of enabled features, and the default build turns on features of shared
dependencies (through rerun, pyo3 and the dev-dependencies) that the lean build
would not, so every crate above such a dependency would be compiled twice. The root
`Cargo.toml` turns those features on for the lean build too; this script compares
the two builds' feature sets (from `cargo tree`) and names what is missing.

Target dependencies are compared exactly; build scripts' and procedural macros'
dependencies (the host side, which `cargo tree` does not tell apart per package)
only by membership. Exit status 1 on a difference, else 0 (2: usage).
"""

import subprocess
import sys
from pathlib import Path

LEAN = ["-p", "oodwatch", "--no-default-features"]
FULL = ["--workspace"]


def parse(text):
    """`cargo tree --prefix none -f '{p}|{f}'` lines -> {package: [feature sets]}."""
    packages = {}
    for line in text.splitlines():
        if "|" not in line:
            continue
        package, features = line.split("|", 1)
        package = package.split(" (")[0].strip()
        features = frozenset(f for f in features.split(" (")[0].strip().split(",") if f)
        entries = packages.setdefault(package, [])
        if features not in entries:
            entries.append(features)
    return packages


def differences(lean_target, full_target, lean_all, full_all):
    """Messages for each package whose lean features the default build lacks."""
    messages = []
    for package, entries in sorted(lean_target.items()):
        if package.startswith("oodwatch "):
            continue
        full = full_target.get(package, [])
        if not full:
            messages.append(f"{package}: in the lean build but not in the default build")
        elif sorted(map(sorted, entries)) != sorted(map(sorted, full)):
            missing = set().union(*full) - set().union(*entries)
            messages.append(f"{package}: the lean build's features {sorted(set().union(*entries))}"
                            f" are not the default build's {sorted(set().union(*full))}"
                            f" (add {sorted(missing)} under [dependencies])")
    for package, entries in sorted(lean_all.items()):
        if package.startswith("oodwatch "):
            continue
        for features in entries:
            # The target side's set was compared above; any other set of the
            # package is a host side's.
            if features in lean_target.get(package, []):
                continue
            if features not in full_all.get(package, []):
                options = [sorted(f) for f in full_all.get(package, [])]
                messages.append(f"{package} (build side): the lean build's features"
                                f" {sorted(features)} are none of the default build's {options}"
                                " (add the missing ones under [build-dependencies])")
    return messages


def tree(workspace, selection, edges):
    out = subprocess.run(
        ["cargo", "tree", *selection, "-e", edges, "--prefix", "none", "-f", "{p}|{f}"],
        cwd=workspace, check=True, capture_output=True, text=True).stdout
    return parse(out)


def main(argv):
    if len(argv) > 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    workspace = Path(argv[1]) if len(argv) == 2 else Path(__file__).resolve().parent.parent
    messages = differences(
        tree(workspace, LEAN, "normal,no-proc-macro"),
        tree(workspace, FULL, "normal,dev,no-proc-macro"),
        tree(workspace, LEAN, "normal,build"),
        tree(workspace, FULL, "normal,build,dev"),
    )
    for m in messages:
        print(m)
    if messages:
        print(f"{len(messages)} dependencies would be compiled twice (see the root Cargo.toml)")
        return 1
    print("feature unification: the lean build reuses the default build's dependencies")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
