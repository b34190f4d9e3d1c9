#!/usr/bin/env python3
"""Kill test: `kill -9` at random moments of montecarlo, faults, leaderboard,
tune and report, each over an earlier set of its outputs, and check that
every file under its final name is whole and that the files belong to one
set (all the earlier set's, or all the new one's). With --tmpfs, the same on
a 64 KiB tmpfs (root only), where the new set does not fit: the command must
fail and leave the earlier set as it was.

    python3 scripts/kill_test.py --bin target/ci/hsmc [--kills 20] [--tmpfs]

Exit status 0 if every check held. docs/robustness.md gives the results.
"""

import argparse
import hashlib
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

# name, the command's arguments (the outputs in the working folder), the
# arguments that make the earlier set differ (another seed).
COMMANDS = [
    ("montecarlo", ["montecarlo", "--scenario", "setpoint", "--controller", "pid",
                    "--runs", "64", "--out", "mc.csv"], ["--seed", "100"]),
    ("faults", ["faults", "--scenario", "setpoint", "--runs", "1", "--out-dir", "."],
     ["--seed", "50"]),
    ("leaderboard", ["leaderboard", "--runs", "1", "--scenarios", "setpoint",
                     "--conditions", "nominal", "--out-dir", "."], ["--seed", "100"]),
    ("tune", ["tune", "--controller", "pid", "--budget", "10", "--out", "t.toml"],
     ["--seed", "2"]),
    ("report", ["report", "--out-dir", "."], ["--seed", "2"]),
]


def files(d):
    """The files under their final names (hidden temporaries left out)."""
    out = {}
    for root, _, names in os.walk(d):
        for n in names:
            if n.startswith(".hsmc-") or n.endswith(".partial") or n.endswith(".lock"):
                continue
            p = os.path.join(root, n)
            with open(p, "rb") as f:
                out[os.path.relpath(p, d)] = hashlib.sha256(f.read()).hexdigest()
    return out


def run(binary, args, cwd, timeout=900):
    return subprocess.run([binary, *args], cwd=cwd, capture_output=True, timeout=timeout)


def reference_sets(binary, args, old_args, base):
    """The earlier set and the new set, each from an uninterrupted run."""
    sets = {}
    for name, a in (("old", args + old_args), ("new", args)):
        d = os.path.join(base, name)
        os.makedirs(d)
        t0 = time.monotonic()
        p = run(binary, a, d)
        if p.returncode != 0:
            sys.exit(f"{' '.join(a)}: {p.stderr.decode()}")
        sets[name] = (d, files(d), time.monotonic() - t0)
    return sets


def check(name, got, old, new, problems):
    """Every final file belongs to the earlier set or to the new one, and
    all of them to the same one."""
    owner = set()
    for f, h in got.items():
        if old.get(f) == h and new.get(f) == h:
            continue
        if old.get(f) == h:
            owner.add("old")
        elif new.get(f) == h:
            owner.add("new")
        else:
            problems.append(f"{name}: {f} is in neither set (torn or foreign)")
    if len(owner) > 1:
        problems.append(f"{name}: a mixed set {sorted(got)}")
    if set(got) not in (set(old), set(new)) and not owner <= {"old"}:
        problems.append(f"{name}: files {sorted(got)} are not one set's")
    return owner


def kill_runs(binary, name, args, sets, kills, base, problems, rng):
    old_dir, old, _ = sets["old"]
    _, new, secs = sets["new"]
    seen = {"old": 0, "new": 0}
    for k in range(kills):
        d = os.path.join(base, f"{name}-{k}")
        shutil.copytree(old_dir, d)
        p = subprocess.Popen([binary, *args], cwd=d, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0, secs * 1.1))
        p.send_signal(signal.SIGKILL)
        p.wait()
        owner = check(f"{name} kill {k}", files(d), old, new, problems)
        seen["new" if "new" in owner else "old"] += 1
        if name == "montecarlo":
            # The killed batch resumes to the uninterrupted file.
            r = run(binary, args + ["--resume"], d)
            if r.returncode != 0 or files(d).get("mc.csv") != new["mc.csv"]:
                problems.append(f"montecarlo kill {k}: --resume did not give the batch's file")
        shutil.rmtree(d)
    return seen


def tmpfs_runs(binary, name, args, sets, base, problems):
    """On a 64 KiB tmpfs holding the earlier set (as much of it as fits)."""
    old_dir, _, _ = sets["old"]
    mnt = os.path.join(base, f"tmpfs-{name}")
    os.makedirs(mnt)
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", mnt], check=True)
    try:
        # The earlier set's files that fit; the new set then cannot.
        for f in sorted(os.listdir(old_dir)):
            try:
                shutil.copy(os.path.join(old_dir, f), mnt)
            except OSError:
                break
        before = files(mnt)
        p = run(binary, args, mnt)
        after = files(mnt)
        msg = p.stderr.decode().strip().splitlines()
        if p.returncode == 0:
            # Everything fitted: then it must be the new set, whole.
            if after != sets["new"][1]:
                problems.append(f"{name} on tmpfs: exit 0 but not the new set")
            return "fitted"
        if after != before:
            problems.append(f"{name} on tmpfs: the earlier files changed ({p.returncode})")
        if len(msg) != 1 or len(msg[0]) >= 300:
            problems.append(f"{name} on tmpfs: not a one-line message: {msg}")
        leftovers = [f for f in os.listdir(mnt) if f.startswith(".hsmc-")]
        if leftovers:
            problems.append(f"{name} on tmpfs: temporaries left {leftovers}")
        return f"refused (exit {p.returncode}): {msg[0] if msg else ''}"
    finally:
        subprocess.run(["umount", mnt], check=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--only", default="")
    ap.add_argument("--tmpfs", action="store_true")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    binary = os.path.abspath(a.bin)
    rng = random.Random(a.seed)
    problems = []
    with tempfile.TemporaryDirectory(prefix="hsmc-kill-") as base:
        for name, args, old_args in COMMANDS:
            if a.only and name not in a.only.split(","):
                continue
            sets = reference_sets(binary, args, old_args, os.path.join(base, name))
            seen = kill_runs(binary, name, args, sets, a.kills, base, problems, rng)
            line = (f"{name}: {a.kills} kills in {sets['new'][2]:.1f} s runs: "
                    f"{seen['old']} left the earlier set, {seen['new']} the new one")
            if a.tmpfs:
                line += "; 64 KiB tmpfs: " + tmpfs_runs(binary, name, args, sets, base, problems)
            print(line, flush=True)
    for p in problems:
        print("FAIL", p)
    print(f"{len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
