#!/usr/bin/env python3
"""Checks that every front end builds the shared dependencies with the same
features, so that none recompiles what another built (crates/workspace-hack).

Compares, package by package, the features `cargo tree` resolves for the
README's main command (hsmc-cli), the tests (the workspace with its
dev-dependencies), the Python module (hsmc-py as maturin builds it) and the
C library (hsmc-ffi); prints each difference and exits 1 if there is one.
"""
import subprocess
import sys

BUILDS = {
    "main command (-p hsmc-cli)": ["-p", "hsmc-cli", "-e", "normal,build"],
    "tests (--workspace)": ["--workspace", "-e", "all"],
    "Python module (-p hsmc-py)": ["-p", "hsmc-py", "-e", "normal,build", "--features", "pyo3/extension-module"],
    "C library (-p hsmc-ffi)": ["-p", "hsmc-ffi", "-e", "normal,build"],
}
# The Python extension's own crates differ in the feature maturin adds.
OWN = {"pyo3", "pyo3-ffi", "pyo3-build-config", "pyo3-macros", "pyo3-macros-backend", "hsmc-py"}
# What a build may select otherwise, and why: the C library leaves out
# hsmc-sim's rayon batches (scripts/invariants.sh, 8), so it and the crates
# above hsmc-sim differ there.
ALLOWED = {"C library (-p hsmc-ffi)": {"hsmc-sim", "hsmc-ffi"}}


def features(args):
    run = subprocess.run(
        ["cargo", "tree", "--locked", "--prefix", "none", "-f", "{p}|{f}", *args],
        capture_output=True, text=True,
    )
    if run.returncode != 0:
        sys.exit(f"cargo tree {' '.join(args)} failed: {run.stderr.strip()}")
    out = run.stdout
    seen = {}
    for line in out.splitlines():
        line = line.removesuffix(" (*)")
        if "|" not in line:
            continue
        pkg, feats = line.split("|", 1)
        name_version = " ".join(pkg.split()[:2])
        seen.setdefault(name_version, set()).add(feats.strip())
    return seen


def main():
    trees = {name: features(args) for name, args in BUILDS.items()}
    bad = 0
    names = list(trees)
    reference = trees[names[1]]
    for name in names:
        for pkg, feats in sorted(trees[name].items()):
            if pkg.split()[0] in OWN | ALLOWED.get(name, set()):
                continue
            # A package can be built twice (for the build scripts and for
            # the target): each of its builds must be one the tests make.
            ref = reference.get(pkg)
            if ref is not None and not feats <= ref:
                print(f"{name}: {pkg} with {sorted(feats)}, the tests with {sorted(ref)}")
                bad += 1
    if bad:
        print(f"{bad} differences: add the tests' features to crates/workspace-hack/Cargo.toml", file=sys.stderr)
        return 1
    print("every front end builds its shared dependencies with the same features")
    return 0


if __name__ == "__main__":
    sys.exit(main())
