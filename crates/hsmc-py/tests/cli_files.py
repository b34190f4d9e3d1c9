"""What both test files need of the CLI (HSMC_BIN: the hsmc binary) and its CSV files."""

import csv
import math
import os
import subprocess

BIN = os.environ.get("HSMC_BIN", "target/release/hsmc")


def cli(*args, cwd):
    """Runs `hsmc ARGS` in `cwd`; its standard output, or an AssertionError with its message."""
    p = subprocess.run([BIN, *args], cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError(f"hsmc {' '.join(args)}: {p.stderr}")
    return p.stdout


def read_csv(path):
    """The header and the rows of a CSV file."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def cell(s):
    """A CSV cell as a float (NaN for an empty one)."""
    return math.nan if s == "" else float(s)
