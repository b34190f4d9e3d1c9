"""Screenshots of an interactive report (docs/report/*.png) and its load time.

    python scripts/report_screenshots.py REPORT.html OUT_DIR

Opens the page in Debian's headless Chromium with the browser test's
settings (scripts/tests/test_report_browser.py), prints the load time of
five fresh opens, and saves the scenario view of the set point with the
paper preset (zoomed to its first two seconds, the mouse at 1 s), the
leaderboard and the
fault suite.
"""

import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "tests"))
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from test_report_browser import browser  # noqa: E402

# Where the mouse rests for a shot (the readout shows that time's values).
HOVER = {"scenario": '.view[data-view="setpoint-paper"] .chart[data-column="z"] .u-over'}

SHOTS = {
    "scenario": """
        window.hsmc.showTab('flights', 'setpoint-paper');
        window.hsmc.charts.find(c => c.view === 'setpoint-paper').u.setScale('x', {min: 0, max: 2});
        document.querySelector('.view[data-view="setpoint-paper"] .grid').scrollIntoView();
        window.scrollBy(0, -110);""",
    "leaderboard": "window.hsmc.showTab('leaderboard'); window.scrollTo(0, 0);",
    "faults": "window.hsmc.showTab('faults'); window.scrollTo(0, 0);",
}


def main():
    page, out = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    loads, every = [], []
    for _ in range(5):
        d = browser()
        d.get(page.as_uri())
        loads.append(d.execute_script("return performance.getEntriesByType('navigation')[0].loadEventEnd"))
        every.append(d.execute_script("""
            const t0 = performance.now();
            for (const v of window.hsmc.data.tabs[0].views) window.hsmc.showTab('flights', v.id);
            for (const t of window.hsmc.data.tabs.slice(1)) window.hsmc.showTab(t.id);
            return performance.now() - t0;"""))
        d.quit()
    print(f"{page.stat().st_size / 1e6:.2f} MB; load event {min(loads):.0f}-{max(loads):.0f} ms "
          f"(median {statistics.median(loads):.0f}); every view and tab drawn in "
          f"{min(every):.0f}-{max(every):.0f} ms more")
    d = browser()
    d.get(page.as_uri())
    for name, script in SHOTS.items():
        d.execute_script(script)
        if name in HOVER:
            ActionChains(d).move_to_element(d.find_element(By.CSS_SELECTOR, HOVER[name])).perform()
        time.sleep(0.3)
        d.save_screenshot(str(out / f"{name}.png"))
    d.quit()


if __name__ == "__main__":
    main()
