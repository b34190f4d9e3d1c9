"""The interactive report in a real browser: Debian's Chromium, driven by
Selenium through Debian's ChromeDriver (nothing downloaded by the test).

Builds a report with `hsmc report --from` over the outputs of compare (a set
point with the published curves, a decimated trajectory), montecarlo, faults,
leaderboard and tune, opens it headless and checks what a reader would: no console
error, every chart drawn, a controller's toggle hiding it in every chart, the
hover readout equal to the CSV, and the leaderboard's numbers equal to
leaderboard.json. HSMC_BIN names the CLI; HSMC_SCREENSHOTS, if set, is a
folder for screenshots of each tab.
"""

import csv
import json
import os
import pathlib
import subprocess
import tempfile
import time
import unittest

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

ROOT = pathlib.Path(__file__).resolve().parents[2]
HSMC = os.environ.get("HSMC_BIN", str(ROOT / "target" / "ci" / "hsmc"))
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
# The readout prints six significant digits of an f32 (seven): a relative
# error below 1e-5 is the display's, anything larger a wrong value.
READOUT_RTOL = 1e-5


def hsmc(*args, cwd):
    subprocess.run([HSMC, *args], cwd=cwd, check=True, stdout=subprocess.DEVNULL)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def browser():
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    # As the machine's notes ask: no background networking (the network is
    # closed), a fresh profile, no sandbox as root.
    for a in [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1500,1000",
        "--user-data-dir=" + tempfile.mkdtemp(prefix="hsmc-chromium-"),
    ]:
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)


# Pixels of a canvas that are not background (transparent or white).
DRAWN_PIXELS = """
const c = arguments[0], ctx = c.getContext('2d');
const d = ctx.getImageData(0, 0, c.width, c.height).data;
let n = 0;
for (let i = 0; i < d.length; i += 4)
  if (d[i + 3] > 0 && !(d[i] > 250 && d[i + 1] > 250 && d[i + 2] > 250)) n++;
return n;
"""

# Pixels within a few levels of one colour.
COLOUR_PIXELS = """
const c = arguments[0], [r, g, b] = arguments[1], ctx = c.getContext('2d');
const d = ctx.getImageData(0, 0, c.width, c.height).data;
let n = 0;
for (let i = 0; i < d.length; i += 4)
  if (d[i + 3] > 200 && Math.abs(d[i] - r) < 6 && Math.abs(d[i + 1] - g) < 6 && Math.abs(d[i + 2] - b) < 6) n++;
return n;
"""


class ReportInBrowser(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="hsmc-report-browser-"))
        t = cls.tmp
        hsmc("compare", "--scenario", "setpoint", "--preset", "paper", "--out-dir", "set", cwd=t)
        hsmc("compare", "--scenario", "trajectory", "--out-dir", "traj", cwd=t)
        hsmc("leaderboard", "--runs", "2", "--scenarios", "setpoint,square",
             "--conditions", "nominal,wind", "--out-dir", "lb", "--jobs", "2", cwd=t)
        hsmc("faults", "--scenario", "setpoint", "--runs", "2", "--out-dir", "faults", cwd=t)
        (t / "mc").mkdir()
        for c in ["ahsmc", "pid"]:
            hsmc("montecarlo", "--scenario", "setpoint", "--controller", c, "--runs", "30",
                 "--perturb", "mass=0.1", "--out", f"mc/{c}.csv", cwd=t)
        (t / "tune").mkdir()
        hsmc("tune", "--controller", "pid", "--budget", "10", "--seeds", "1..1",
             "--scenarios", "setpoint", "--out", "tune/pid.toml", cwd=t)
        ref = pathlib.Path(os.environ.get("HSMC_SHARED_DIR", ROOT.parent / "shared")) / "reference" / "scenario1"
        args = ["report", "--out-dir", "page"]
        for d in ["set", "traj", "lb", "faults", "mc", "tune"]:
            args += ["--from", d]
        if ref.is_dir():
            args += ["--reference-dir", str(ref)]
        hsmc(*args, cwd=t)
        cls.page = t / "page" / "report.html"
        cls.driver = browser()
        start = time.perf_counter()
        cls.driver.get(cls.page.as_uri())
        cls.load_seconds = time.perf_counter() - start
        print(f"\nreport of {cls.page.stat().st_size / 1e6:.2f} MB loaded in {cls.load_seconds:.2f} s")

    @classmethod
    def tearDownClass(cls):
        cls.driver.quit()

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)

    def shot(self, name):
        d = os.environ.get("HSMC_SCREENSHOTS")
        if d:
            pathlib.Path(d).mkdir(parents=True, exist_ok=True)
            self.driver.save_screenshot(str(pathlib.Path(d) / f"{name}.png"))

    def center(self, element):
        # Into the middle of the window, clear of the sticky header.
        self.js("arguments[0].scrollIntoView({block: 'center'})", element)

    def show(self, tab, view=None):
        self.js("window.hsmc.showTab(arguments[0], arguments[1])", tab, view)

    def views(self):
        return self.js("return window.hsmc.data.tabs.find(t => t.id === 'flights').views.map(v => v.id)")

    def test_a_no_console_errors(self):
        for v in self.views():
            self.show("flights", v)
        for t in ["leaderboard", "faults", "montecarlo", "tuning"]:
            self.show(t)
        errors = [e for e in self.driver.get_log("browser") if e["level"] == "SEVERE"]
        self.assertEqual(errors, [])

    def test_every_chart_is_drawn(self):
        views = self.views()
        self.assertEqual(len(views), 2)
        for v in views:
            self.show("flights", v)
            box = self.driver.find_element(By.CSS_SELECTOR, f'.view[data-view="{v}"]')
            charts = box.find_elements(By.CSS_SELECTOR, ".chart")
            # The 16 figures, the top surface, its Lyapunov value, the NIS.
            self.assertEqual(len(charts), 19, v)
            for ch in charts:
                canvas = ch.find_element(By.TAG_NAME, "canvas")
                self.assertGreater(self.js(DRAWN_PIXELS, canvas), 2000, ch.get_attribute("data-column"))
            path = box.find_element(By.CSS_SELECTOR, ".path3 canvas")
            self.assertGreater(self.js(DRAWN_PIXELS, path), 2000)
            self.shot(f"flights-{v}")
        self.show("montecarlo")
        hist = self.driver.find_elements(By.CSS_SELECTOR, 'section[data-tab="montecarlo"] .chart canvas')
        self.assertGreater(len(hist), 5)
        for c in hist:
            self.assertGreater(self.js(DRAWN_PIXELS, c), 500)
        self.shot("montecarlo")
        self.show("tuning")
        tuning = self.driver.find_element(By.CSS_SELECTOR, 'section[data-tab="tuning"] .chart canvas')
        self.assertGreater(self.js(DRAWN_PIXELS, tuning), 500)
        toml = self.driver.find_element(By.CSS_SELECTOR, 'section[data-tab="tuning"] pre.toml').text
        self.assertEqual(toml.strip(), (self.tmp / "tune" / "pid.toml").read_text().strip())

    def test_a_toggle_hides_the_controller_everywhere(self):
        for v in self.views():
            self.show("flights", v)
        self.show("montecarlo")
        self.show("flights", self.views()[0])
        hex_colour = self.js("return window.hsmc.data.controllers.find(c => c.name === 'pid').colour")
        pid = [int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)]
        canvas = self.driver.find_element(By.CSS_SELECTOR, '.view .chart[data-column="fz"] canvas')
        self.assertGreater(self.js(COLOUR_PIXELS, canvas, pid), 20)
        self.center(canvas)
        self.driver.find_element(By.CSS_SELECTOR, '.toggles button[data-controller="pid"]').click()
        try:
            shown = self.js("""
                const out = [];
                for (const c of window.hsmc.charts)
                  c.lines.forEach((l, i) => { if (l.controller === 'pid') out.push([c.view, c.column, c.u.series[i + 1].show]); });
                return out;""")
            # Every chart of both views and every histogram has PID lines.
            self.assertGreaterEqual(len(shown), 2 * 19)
            self.assertTrue(all(s is False for _, _, s in shown), [s for s in shown if s[2]])
            self.assertEqual(self.js(COLOUR_PIXELS, canvas, pid), 0)
            path = self.driver.find_element(By.CSS_SELECTOR, ".view .path3 canvas")
            self.assertEqual(self.js(COLOUR_PIXELS, path, pid), 0)
            # A click on a legend entry toggles it back everywhere.
            self.js("""
                const c = window.hsmc.charts.find(c => c.column === 'x');
                const i = c.lines.findIndex(l => l.controller === 'pid' && l.role === 'run');
                c.u.root.querySelectorAll('.u-legend .u-series')[i + 1].querySelector('th').click();""")
            self.assertEqual(self.js("return [...window.hsmc.hidden]"), [])
            self.assertGreater(self.js(COLOUR_PIXELS, canvas, pid), 20)
        finally:
            self.js("window.hsmc.setShown('pid', true)")

    def test_time_axes_and_cursors_are_linked(self):
        view = self.views()[1]
        self.show("flights", view)
        self.js("""
            const cs = window.hsmc.charts.filter(c => c.view === arguments[0]);
            cs[3].u.setScale('x', {min: 12.5, max: 20.25});""", view)
        scales = self.js("return window.hsmc.charts.filter(c => c.view === arguments[0]).map(c => [c.u.scales.x.min, c.u.scales.x.max])", view)
        self.assertEqual(len(scales), 19)
        self.assertTrue(all(s == [12.5, 20.25] for s in scales), scales)
        # Another view keeps its own axis.
        other = self.js("return window.hsmc.charts.filter(c => c.view === arguments[0]).map(c => c.u.scales.x.max)", self.views()[0])
        self.assertTrue(all(m < 16 for m in other), other)
        over = self.driver.find_element(By.CSS_SELECTOR, f'.view[data-view="{view}"] .chart[data-column="y"] .u-over')
        self.center(over)
        ActionChains(self.driver).move_to_element_with_offset(over, 0, 0).perform()
        # Each chart's cursor at its own kept sample nearest that time: within
        # the gap between its kept samples there.
        times = self.js("""
            return window.hsmc.charts.filter(c => c.view === arguments[0]).map(c => {
              const i = c.u.cursor.idx, t = c.u.data[0];
              if (i == null) return null;
              return [t[i], Math.max(t[Math.min(i + 1, t.length - 1)] - t[i], t[i] - t[Math.max(i - 1, 0)])];
            });""", view)
        t_y = times[1][0]
        self.assertTrue(all(t is not None and abs(t[0] - t_y) <= t[1] + 1e-6 for t in times), times)
        times = [t[0] for t in times]
        self.assertTrue(12.5 < times[1] < 20.25)
        self.js("window.hsmc.charts.filter(c => c.view === arguments[0])[0].u.setScale('x', {min: 0, max: 60})", view)

    def hover_check(self, view, csv_dir, scenario, column, fraction):
        self.show("flights", view)
        chart = self.js("return window.hsmc.charts.findIndex(c => c.view === arguments[0] && c.column === arguments[1])", view, column)
        over = self.driver.find_element(By.CSS_SELECTOR, f'.view[data-view="{view}"] .chart[data-column="{column}"] .u-over')
        self.center(over)
        w = over.size["width"]
        ActionChains(self.driver).move_to_element_with_offset(over, int(w * (fraction - 0.5)), 0).perform()
        idx = self.js("return window.hsmc.charts[arguments[0]].u.cursor.idx", chart)
        self.assertIsNotNone(idx)
        t = self.js("return window.hsmc.charts[arguments[0]].u.data[0][arguments[1]]", chart, idx)
        legend = self.js("""
            const c = window.hsmc.charts[arguments[0]];
            const rows = c.u.root.querySelectorAll('.u-legend .u-series');
            return c.lines.map((l, i) => [l.controller, l.role, rows[i + 1].querySelector('.u-value').textContent]);""", chart)
        time_readout = float(self.js("return window.hsmc.charts[arguments[0]].u.root.querySelector('.u-legend .u-series .u-value').textContent", chart))
        self.assertAlmostEqual(time_readout, t, places=2)
        checked = 0
        for controller, role, text in legend:
            if role != "run":
                continue
            rows = read_csv(self.tmp / csv_dir / f"{scenario}_{controller}.csv")
            row = min(rows, key=lambda r: abs(float(r["t"]) - t))
            self.assertLess(abs(float(row["t"]) - t), 1e-5, "the readout's time is a logged sample")
            want = float(row[column])
            got = float(text)
            self.assertLessEqual(abs(got - want), READOUT_RTOL * max(abs(want), 1e-3), (controller, t, text, want))
            checked += 1
        self.assertEqual(checked, len(list((self.tmp / csv_dir).glob("*.csv"))))
        return t

    def test_hover_readout_is_the_csv_value(self):
        views = self.views()
        self.hover_check(views[0], "set", "setpoint", "x", 0.1)
        self.hover_check(views[0], "set", "setpoint", "fz", 0.37)
        # The trajectory's charts are decimated: still logged samples.
        kept, samples = self.js("const v = window.hsmc.data.tabs[0].views[1].charts.find(c => c.column === 'c1'); return [v.kept, v.samples]")
        self.assertLess(kept, samples)
        self.hover_check(views[1], "traj", "trajectory", "c1", 0.63)
        self.hover_check(views[1], "traj", "trajectory", "z", 0.25)

    def test_leaderboard_numbers_equal_its_json(self):
        self.show("leaderboard")
        self.shot("leaderboard")
        cells = json.loads((self.tmp / "lb" / "leaderboard.json").read_text())
        rows = self.driver.find_elements(By.CSS_SELECTOR, "table.leaderboard tbody tr")
        self.assertEqual(len(rows), len(cells))
        key = lambda c: (c["scenario"], c["condition"], c["controller"], c["gains"])
        by_key = {key(c): c for c in cells}
        got = self.js("""
            return [...document.querySelectorAll('table.leaderboard tbody tr')].map(tr => [
              [tr.dataset.scenario, tr.dataset.condition, tr.dataset.controller, tr.dataset.gains],
              [...tr.querySelectorAll('td[data-field]')].map(td => [td.dataset.field, td.dataset.v, td.textContent])]);""")
        checked = 0
        for k, fields in got:
            cell = by_key[tuple(k)]
            for field, v, text in fields:
                want = cell
                for part in field.split("."):
                    want = want[int(part)] if isinstance(want, list) else want[part]
                if want is None:
                    self.assertEqual((v, text), ("", "–"))
                    continue
                if field == "rank" and want == 0:
                    self.assertEqual((v, text), ("0", "–"), "rank 0: not ranked")
                    continue
                self.assertEqual(float(v), float(want), (k, field))
                # Millimetres for RMSEs and shares, 0.01 % for overshoot.
                digits = 0 if field in ("rank", "runs", "diverged") else 2 if field == "overshoot" else 3
                self.assertEqual(text, f"{want:.{digits}f}", (k, field))
                checked += 1
        self.assertGreater(checked, 10 * len(cells))
        # Each heading is over the field its cells show.
        heads = self.js("""
            const t = document.querySelector('table.leaderboard');
            const hs = [...t.querySelectorAll('th')].map(h => h.textContent);
            return [...t.tBodies[0].rows[0].cells].map((td, i) => [hs[i], td.dataset.field || null]);""")
        want = {"rank": "rank", "diverged": "diverged", "position RMSE (m)": "position_rmse.mean",
                "low (m)": "position_rmse.lo", "high (m)": "position_rmse.hi", "RMSE x (m)": "rmse.0.mean",
                "RMSE y (m)": "rmse.1.mean", "RMSE z (m)": "rmse.2.mean", "RMSE ψ (rad)": "rmse.3.mean",
                "overshoot (%)": "overshoot"}
        got_heads = {h: f for h, f in heads if h in want}
        self.assertEqual(got_heads, want)
        # Sorting by a column orders the rows by its values.
        table = self.driver.find_element(By.CSS_SELECTOR, "table.leaderboard")
        head = table.find_elements(By.TAG_NAME, "th")[5]
        self.center(head)
        head.click()
        vals = [float(td.get_attribute("data-v")) for td in table.find_elements(By.CSS_SELECTOR, 'td[data-field="position_rmse.mean"]')]
        self.assertEqual(vals, sorted(vals))

    def test_fault_heat_map_shows_every_share(self):
        self.show("faults")
        rows = [r for r in read_csv(self.tmp / "faults" / "faults_setpoint.csv") if not r["not_applicable"]]
        cells = self.driver.find_elements(By.CSS_SELECTOR, "table.heat td.cell[data-tip]")
        self.assertEqual(len(cells), len(rows))
        self.center(cells[0])
        # Each share's bar in its Okabe-Ito colour, as wide as the share.
        first = rows[0]
        bars = self.js("""
            return [...arguments[0].querySelectorAll('.stack span')].map(s => [getComputedStyle(s).backgroundColor, s.style.width]);""", cells[0])
        colours = ["rgb(0, 114, 178)", "rgb(86, 180, 233)", "rgb(230, 159, 0)", "rgb(0, 0, 0)"]
        self.assertEqual([b[0] for b in bars], colours)
        for (colour, width), share in zip(bars, ["held", "degraded", "lost", "diverged"]):
            self.assertAlmostEqual(float(width.rstrip("%")), 100 * float(first[share]), places=6)
        ActionChains(self.driver).move_to_element(cells[0]).perform()
        tip = self.driver.find_element(By.ID, "tooltip")
        self.assertTrue(tip.is_displayed())
        self.assertIn(f"held {100 * float(first['held']):.0f} %", tip.text)
        self.assertIn(f"lost {100 * float(first['lost']):.0f} %", tip.text)
        self.shot("faults")


if __name__ == "__main__":
    unittest.main()


# A name a user chose (a controller of their own in a Monte Carlo CSV, a
# scenario, a fault and its severity in a suite's table, a divergence
# reason in a run's summary) that would run script if it reached the page
# as HTML.
HOSTILE = "<img src=x onerror=window.pwned=1>&amp;"


class HostileNamesInBrowser(unittest.TestCase):
    """Every view shows user-chosen names as text: nothing they hold runs,
    and the reader sees them as written."""

    @classmethod
    def setUpClass(cls):
        t = cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="hsmc-report-hostile-"))
        hsmc("compare", "--scenario", "setpoint", "--out-dir", "set", cwd=t)
        hsmc("faults", "--scenario", "setpoint", "--runs", "2", "--out-dir", "faults", cwd=t)
        (t / "mc").mkdir()
        hsmc("montecarlo", "--scenario", "setpoint", "--controller", "pid", "--runs", "3",
             "--out", "mc/pid.csv", cwd=t)

        def rewrite(path, edit):
            rows = read_csv(path)
            for r in rows:
                edit(r)
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)

        def mc(r):
            r["controller"], r["scenario"] = HOSTILE + "c", HOSTILE + "s"

        def fault(r):
            if r["fault"] == "wind":
                r["fault"], r["severity"] = HOSTILE + "f", HOSTILE + "v"

        rewrite(t / "mc" / "pid.csv", mc)
        rewrite(t / "faults" / "faults_setpoint.csv", fault)
        summary = t / "set" / "setpoint_pid.json"
        j = json.loads(summary.read_text())
        j["diverged"] = HOSTILE + "d"
        summary.write_text(json.dumps(j))
        hsmc("report", "--out-dir", "page", "--from", "set", "--from", "mc", "--from", "faults", cwd=t)
        cls.driver = browser()
        cls.driver.get((t / "page" / "report.html").as_uri())

    @classmethod
    def tearDownClass(cls):
        cls.driver.quit()

    def test_hostile_names_are_text_in_every_view(self):
        js = self.driver.execute_script
        tabs = js("return window.hsmc.data.tabs.map(t => t.id)")
        self.assertEqual(set(tabs), {"flights", "faults", "montecarlo"}, tabs)
        seen = ""
        for tab in tabs:
            views = js("const t = window.hsmc.data.tabs.find(t => t.id === arguments[0]);"
                       "return t.views ? t.views.map(v => v.id) : [null]", tab)
            for view in views:
                js("window.hsmc.showTab(arguments[0], arguments[1])", tab, view)
                time.sleep(0.2)
                seen += js("return document.body.innerText")
                self.assertIsNone(js("return window.pwned === undefined ? null : window.pwned"),
                                  f"{tab}/{view}: a name ran as script")
                self.assertEqual(js("return document.querySelectorAll('img[src=\"x\"]').length"), 0,
                                 f"{tab}/{view}: a name became an element")
        # Each name is shown as written, entity and all.
        for suffix in "csfvd":
            self.assertIn(HOSTILE + suffix, seen, f"the name ending in {suffix!r} is not shown")
