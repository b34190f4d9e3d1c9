#!/usr/bin/env python3
"""Converts the published MATLAB figures (.fig) into the CSV layout hsmc reads.

The authors' public repository of the paper's Simulink models
(aralab-unr/HSMC-EKF-for-Quadrotor-UAVs on GitHub) holds one .fig per
published figure, for example ``HSMC_Kalman Fillter/setpoint/figure/xuav.fig``.
Each is a MAT-file whose ``hgS_070000`` struct is the figure's object tree;
its ``line`` objects carry ``XData`` (time), ``YData`` and ``DisplayName``
(``Reference``, ``PID-EKF``, ``SO-SMC-EKF``, ``AHSMC-EKF``, ...).

    python3 scripts/fig_to_csv.py FIG_DIR OUT_DIR

writes ``OUT_DIR/<scenario>_<signal>uav.csv`` for every ``FIG_DIR/*.fig``:
``t`` (4 decimals), then one column per line in the figure's order, named by
its DisplayName, values with 6 significant digits. The scenario comes from
the file name's suffix (``xuav.fig``: setpoint, ``xsquare.fig``: square,
``xtraject.fig``: trajectory) unless ``--scenario`` names it. Needs numpy
and scipy (``pip install numpy scipy``).
"""

import argparse
import csv
import io
import pathlib
import sys

SUFFIXES = (("uav", "setpoint"), ("square", "square"), ("traject", "trajectory"))


class FigError(Exception):
    pass


def _children(node):
    import numpy as np

    ch = getattr(node, "children", None)
    if ch is None:
        return []
    if isinstance(ch, np.ndarray):
        return [c for c in ch.flat if hasattr(c, "type")]
    return [ch] if hasattr(ch, "type") else []


def _lines(node):
    if getattr(node, "type", None) in ("line", "graph2d.lineseries"):
        yield node
    for c in _children(node):
        yield from _lines(c)


def read_fig(path):
    """The figure's lines as (label, x, y), in the figure's order."""
    import numpy as np
    import scipy.io

    path = pathlib.Path(path)
    try:
        m = scipy.io.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    except NotImplementedError as e:
        raise FigError(f"{path}: a v7.3 (HDF5) MAT-file, which scipy cannot read; "
                       f"re-save it in MATLAB with savefig(fig, name, 'compact') "
                       f"or save -v7 ({e})") from e
    except Exception as e:  # scipy raises ValueError, TypeError, ... on bad files
        raise FigError(f"{path}: not a MATLAB figure ({e})") from e
    roots = [k for k in m if k.startswith("hgS_")]
    if not roots:
        raise FigError(f"{path}: no hgS_* figure struct in the MAT-file")
    out = []
    for n, line in enumerate(_lines(m[roots[0]]), start=1):
        p = line.properties
        label = getattr(p, "DisplayName", None)
        if not isinstance(label, str) or not label:
            raise FigError(f"{path}: line {n} has no DisplayName (the column name)")
        x = np.atleast_1d(np.asarray(p.XData, dtype=float))
        y = np.atleast_1d(np.asarray(p.YData, dtype=float))
        if x.shape != y.shape:
            raise FigError(f"{path}: line {label}: XData has {x.size} points, YData {y.size}")
        out.append((label, x, y))
    if not out:
        raise FigError(f"{path}: no line objects")
    return out


def to_csv(lines):
    """The CSV text: t, then one column per line (all must share XData)."""
    import numpy as np

    t = lines[0][1]
    for label, x, _ in lines[1:]:
        if x.shape != t.shape or not np.array_equal(x, t):
            raise FigError(f"line {label}: its time axis differs from line {lines[0][0]}'s")
    buf = io.StringIO()
    w = csv.writer(buf)  # RFC 4180 line ends (CRLF), as the published CSVs
    w.writerow(["t"] + [label for label, _, _ in lines])
    for k, tk in enumerate(t):
        w.writerow([f"{tk:.4f}"] + [f"{y[k]:.6g}" for _, _, y in lines])
    return buf.getvalue()


def csv_name(fig, scenario=None):
    stem = pathlib.Path(fig).stem
    for suffix, name in SUFFIXES:
        if stem.endswith(suffix) and len(stem) > len(suffix):
            return f"{scenario or name}_{stem[: -len(suffix)]}uav.csv"
    if scenario:
        return f"{scenario}_{stem}uav.csv"
    raise FigError(f"{fig}: cannot tell the scenario from the name (expected *uav.fig, "
                   f"*square.fig or *traject.fig); pass --scenario")


def convert(fig_dir, out_dir, scenario=None):
    figs = sorted(pathlib.Path(fig_dir).glob("*.fig"))
    if not figs:
        raise FigError(f"{fig_dir}: no .fig files")
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for fig in figs:
        target = out_dir / csv_name(fig, scenario)
        target.write_text(to_csv(read_fig(fig)), newline="")
        written.append(target)
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("fig_dir", help="folder of the published .fig files")
    ap.add_argument("out_dir", help="folder for the CSVs (hsmc --reference-dir)")
    ap.add_argument("--scenario", choices=["setpoint", "trajectory", "square"],
                    help="scenario of every file (default: from each file name)")
    a = ap.parse_args(argv)
    try:
        written = convert(a.fig_dir, a.out_dir, a.scenario)
    except (FigError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {len(written)} CSV files to {a.out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
