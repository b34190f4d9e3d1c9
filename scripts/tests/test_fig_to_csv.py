"""Tests of scripts/fig_to_csv.py on figures the tests write themselves."""

import os
import pathlib
import sys
import tempfile
import unittest

import numpy as np
import scipy.io

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import fig_to_csv  # noqa: E402

SHARED = pathlib.Path(os.environ.get("HSMC_SHARED_DIR", ROOT.parent / "shared"))
SHARED_CURVES = SHARED / "reference" / "scenario1"


def shared_or_skip(test, path):
    """The shared file `path`, or skip `test` where it is not (a user's
    clone) and record it in HSMC_SKIPPED_FILE; with HSMC_REQUIRE_SHARED
    set (CI) a missing file fails instead."""
    if path.is_file():
        return path
    if os.environ.get("HSMC_REQUIRE_SHARED"):
        test.fail(f"missing shared file {path} (HSMC_REQUIRE_SHARED is set)")
    skipped = os.environ.get("HSMC_SKIPPED_FILE")
    if skipped:
        with open(skipped, "a") as f:
            f.write(f"{test.id()}\treference/scenario1\n")
    test.skipTest(f"missing shared file {path} (the published curves)")


def node(kind, children=(), **props):
    """One object of a figure's hgS tree, as MATLAB's savefig writes it."""
    n = {"type": kind, "handle": 1.0, "properties": props or {"Tag": ""}, "special": []}
    if children:
        arr = np.empty(len(children), dtype=object)
        arr[:] = list(children)
        n["children"] = arr
    else:
        n["children"] = np.empty(0, dtype=object)
    return n


def write_fig(path, lines, extra_objects=True):
    """A .fig with one axes holding `lines` [(label, x, y)], plus the
    hgtransform and text objects of the published figures."""
    objs = [node("hgtransform")] if extra_objects else []
    for label, x, y in lines:
        props = {"XData": np.asarray(x, dtype=float), "YData": np.asarray(y)}
        if label is not None:
            props["DisplayName"] = label
        objs.append(node("line", **props))
    if extra_objects:
        objs.append(node("text", String="Time (s)"))
    fig = node("figure", [node("axes", objs), node("scribe.legend")])
    scipy.io.savemat(str(path), {"hgS_070000": fig}, format="5")


class FigToCsv(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def test_a_small_figure_gives_the_expected_csv(self):
        figs = self.dir / "figs"
        figs.mkdir()
        t = [0.0, 0.01, 0.02]
        write_fig(figs / "xuav.fig", [
            ("Reference", t, np.array([12, 12, 12], dtype=np.uint8)),
            ("PID-EKF", t, [0.01, 0.0101, 0.010225764]),
            ("AHSMC-EKF", t, [-1.5e-7, 123456.78, 2.0]),
        ])
        out = self.dir / "csv"
        self.assertEqual(fig_to_csv.main([str(figs), str(out)]), 0)
        self.assertEqual([p.name for p in out.iterdir()], ["setpoint_xuav.csv"])
        self.assertEqual(
            (out / "setpoint_xuav.csv").read_bytes(),
            b"t,Reference,PID-EKF,AHSMC-EKF\r\n"
            b"0.0000,12,0.01,-1.5e-07\r\n"
            b"0.0100,12,0.0101,123457\r\n"
            b"0.0200,12,0.0102258,2\r\n",
        )

    def test_the_scenario_comes_from_the_name_or_the_flag(self):
        self.assertEqual(fig_to_csv.csv_name("a/c1uav.fig"), "setpoint_c1uav.csv")
        self.assertEqual(fig_to_csv.csv_name("xhsquare.fig"), "square_xhuav.csv")
        self.assertEqual(fig_to_csv.csv_name("fztraject.fig"), "trajectory_fzuav.csv")
        self.assertEqual(fig_to_csv.csv_name("x.fig", "square"), "square_xuav.csv")
        with self.assertRaisesRegex(fig_to_csv.FigError, "--scenario"):
            fig_to_csv.csv_name("x.fig")

    def test_a_published_curve_survives_the_round_trip_byte_for_byte(self):
        src = shared_or_skip(self, SHARED_CURVES / "setpoint_xuav.csv")
        text = src.read_bytes().decode()
        rows = [r.split(",") for r in text.rstrip("\r\n").split("\r\n")]
        head, body = rows[0], np.array(rows[1:], dtype=float)
        figs = self.dir / "figs"
        figs.mkdir()
        write_fig(figs / "xuav.fig",
                  [(h, body[:, 0], body[:, i]) for i, h in enumerate(head) if i > 0])
        fig_to_csv.convert(figs, self.dir / "csv")
        self.assertEqual((self.dir / "csv" / "setpoint_xuav.csv").read_bytes().decode(), text)

    def test_bad_figures_are_named_in_the_error(self):
        figs = self.dir / "figs"
        figs.mkdir()
        write_fig(figs / "yuav.fig", [("PID-EKF", [0, 1], [1, 2]), (None, [0, 1], [3, 4])])
        with self.assertRaisesRegex(fig_to_csv.FigError, r"yuav\.fig: line 2 has no DisplayName"):
            fig_to_csv.read_fig(figs / "yuav.fig")
        write_fig(figs / "zuav.fig", [("A", [0, 1], [1, 2]), ("B", [0, 2], [3, 4])])
        with self.assertRaisesRegex(fig_to_csv.FigError, "line B: its time axis differs"):
            fig_to_csv.to_csv(fig_to_csv.read_fig(figs / "zuav.fig"))
        (figs / "psiuav.fig").write_bytes(b"not a MAT-file")
        with self.assertRaisesRegex(fig_to_csv.FigError, r"psiuav\.fig: not a MATLAB figure"):
            fig_to_csv.read_fig(figs / "psiuav.fig")
        empty = self.dir / "empty"
        empty.mkdir()
        self.assertEqual(fig_to_csv.main([str(empty), str(self.dir / "out")]), 1)


if __name__ == "__main__":
    unittest.main()
