"""The viewer pages (include/optimark/html/) in a real browser: headless Chromium driven by
Selenium (Debian's chromium, chromium-driver, python3-selenium; scripts/setup installs them).
Skipped, with the reason printed, only where they are missing.

The pages come from the built tool (OPTIMARK_CLI), written into OPTIMARK_VIEWER_OUT. The driver
and the browser start here, on loopback only, and stop at the end of the module. WebGL runs on
SwiftShader, Chromium's CPU renderer: no GPU needed.

The layout page's screenshot (OPTIMARK_VIEWER_OUT/layout.png) is the README's picture.
"""
import csv
import math
import os
import shutil
import subprocess
import time

import pytest

CLI = os.environ.get("OPTIMARK_CLI", "optimark")
OUT = os.environ.get("OPTIMARK_VIEWER_OUT", "/tmp/optimark_viewer")
BACKGROUND = (30, 34, 40)  # #1e2228, the stage behind the face

webdriver = pytest.importorskip("selenium.webdriver", reason="python3-selenium is not installed")
from selenium.webdriver.chrome.options import Options  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.actions.action_builder import ActionBuilder  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select  # noqa: E402


def browser_paths():
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver") or ("/usr/bin/chromedriver" if os.path.exists("/usr/bin/chromedriver") else None)
    return chromium, driver


def run(*args):
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
    return r


@pytest.fixture(scope="module")
def pages():
    """Pages of the built-in capture (layout with twins, evaluate, influence) and of a capture
    with a known gap."""
    os.makedirs(OUT, exist_ok=True)
    p = {k: os.path.join(OUT, k + ".html") for k in ("layout", "evaluate", "influence", "gaps")}
    layout_json = os.path.join(OUT, "layout.json")
    run("layout", "-q", "--mirror", "--json", layout_json, "--html", p["layout"], "--credit", "picture: tests/viewer/test_viewer.py")
    run("evaluate", "-q", "--methods", "qr,variance,farthest", "--counts", "6,12", "--nested",
        "--driving-models", "--html", p["evaluate"])
    run("influence", "-q", "--layout", layout_json, "--out", os.path.join(OUT, "weights.csv"),
        "--html", p["influence"])
    # Four markers, 30 frames; marker "gap" is missing in frames 10-19.
    gaps_csv = os.path.join(OUT, "gaps.csv")
    with open(gaps_csv, "w", newline="") as f:
        w = csv.writer(f)
        names = ["a", "b", "c", "gap"]
        w.writerow(["frame"] + [f"{n}_{a}" for n in names for a in "xyz"])
        for t in range(30):
            row = [t]
            for k, n in enumerate(names):
                xyz = [10.0 * k, 5.0 * k + math.sin(0.3 * t + k), 2.0 * math.cos(0.2 * t * (k + 1))]
                row += ["" if (n == "gap" and 10 <= t < 20) else f"{v:.4f}" for v in xyz]
            w.writerow(row)
    run("layout", "-q", "--input", gaps_csv, "--stride", "1", "--html", p["gaps"])
    with open(layout_json) as f:
        import json
        p["layout_json"] = json.load(f)
    return p


@pytest.fixture(scope="module")
def browser():
    chromium, driver = browser_paths()
    if not chromium or not driver:
        pytest.skip("chromium and chromium-driver are not installed (apt-get install chromium chromium-driver)")
    o = Options()
    o.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--use-angle=swiftshader",
              "--enable-unsafe-swiftshader", "--window-size=1280,800", "--force-device-scale-factor=1",
              "--no-first-run", "--disable-extensions"):
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=Service(driver), options=o)  # chromedriver listens on localhost only
    yield d
    d.quit()


def load(browser, path):
    browser.get("file://" + os.path.abspath(path))
    for _ in range(400):
        if browser.execute_script("return !!(window.optimarkViewer && window.optimarkViewer.ready)"):
            return browser.get_log("browser")
        time.sleep(0.05)
    pytest.fail("the page never became ready: " + repr(browser.get_log("browser")))


def pixel(browser, xy):
    return tuple(browser.execute_script("return optimarkViewer.pixelAt(arguments[0], arguments[1])", xy["x"], xy["y"])[:3])


def click_at(browser, xy):
    a = ActionBuilder(browser)
    a.pointer_action.move_to_location(int(round(xy["x"])), int(round(xy["y"]))).click()
    a.perform()


def test_layout_page_loads_without_console_messages(browser, pages):
    log = load(browser, pages["layout"])
    assert [e for e in log if e["level"] in ("WARNING", "SEVERE")] == []
    # The summary reads as the SVG legend's first lines.
    layout = pages["layout_json"]["layout"]
    chosen = [m for m in layout if "mirror_of" not in m]
    summary = browser.find_element(By.ID, "summary").text
    assert summary.startswith(f"{len(chosen)} layout markers from 141")
    assert f"+ {len(layout) - len(chosen)} mirrored twins" in summary
    assert browser.find_element(By.ID, "credit").text == \
        "built-in synthetic dense capture (optimark synth, seed 1); picture: tests/viewer/test_viewer.py"


def test_markers_are_drawn_where_they_project(browser, pages):
    load(browser, pages["layout"])
    names = [m["name"] for m in pages["layout_json"]["layout"] if "mirror_of" not in m]  # twins are rings
    hits = 0
    for name in names:
        xy = browser.execute_script("return optimarkViewer.screenOf(arguments[0])", name)
        assert xy is not None, name
        hits += pixel(browser, xy) != BACKGROUND
    assert hits == len(names)
    # And the stage's corner, far from the face, is the background: the check can fail.
    assert pixel(browser, {"x": 385, "y": 5}) == BACKGROUND


def test_clicking_a_layout_marker_shows_its_name(browser, pages):
    load(browser, pages["layout"])
    layout = pages["layout_json"]["layout"]
    chosen = [m for m in layout if "mirror_of" not in m]
    twins = [m for m in layout if "mirror_of" in m]
    for m in chosen[:4] + twins[:2]:
        xy = browser.execute_script("return optimarkViewer.screenOf(arguments[0])", m["name"])
        click_at(browser, xy)
        assert browser.find_element(By.ID, "selected-name").text == m["name"]
        info = browser.find_element(By.ID, "info").text
        assert (m["mirror_of"] if "mirror_of" in m else m["region"]) in info
    # Off the face: nothing chosen.
    click_at(browser, {"x": 390, "y": 10})
    assert browser.find_element(By.ID, "info").text == "Click a marker."


def test_dragging_orbits_the_view_and_the_readme_picture(browser, pages):
    load(browser, pages["layout"])
    chosen = [m["name"] for m in pages["layout_json"]["layout"] if "mirror_of" not in m]
    before = browser.execute_script("return optimarkViewer.screenOf(arguments[0])", chosen[0])
    canvas = browser.find_element(By.ID, "view")
    ActionChains(browser).move_to_element_with_offset(canvas, 250, 250).click_and_hold() \
        .move_by_offset(-8, 0).move_by_offset(-8, -6).release().perform()
    after = browser.execute_script("return optimarkViewer.screenOf(arguments[0])", chosen[0])
    assert math.hypot(after["x"] - before["x"], after["y"] - before["y"]) > 5
    # The README's picture: turned a little, every cluster in its colour.
    browser.save_screenshot(os.path.join(OUT, "layout.png"))
    # A click still finds the marker where it is drawn now.
    name = chosen[len(chosen) // 2]
    click_at(browser, browser.execute_script("return optimarkViewer.screenOf(arguments[0])", name))
    assert browser.find_element(By.ID, "selected-name").text == name


def test_the_timeline_moves_the_markers(browser, pages):
    load(browser, pages["layout"])
    name = pages["layout_json"]["layout"][0]["name"]
    before = browser.execute_script("return optimarkViewer.screenOf(arguments[0])", name)
    shot = browser.get_screenshot_as_base64()
    slider = browser.find_element(By.ID, "frame")
    slider.click()
    slider.send_keys(Keys.END)  # the last frame, through the slider's own key handling
    assert browser.execute_script("return optimarkViewer.frame()") == \
        browser.execute_script("return optimarkViewer.frameCount") - 1
    # Some marker moved on screen (the built-in capture's last frame is not the rest pose).
    moved = browser.execute_script("""
      const names = optimarkViewer.layoutNames(); let best = 0;
      optimarkViewer.setFrame(0); const a = names.map(optimarkViewer.screenOf);
      optimarkViewer.setFrame(optimarkViewer.frameCount - 1); const b = names.map(optimarkViewer.screenOf);
      for (let i = 0; i < a.length; ++i) best = Math.max(best, Math.hypot(a[i].x - b[i].x, a[i].y - b[i].y));
      return best;""")
    assert moved > 1.0
    assert browser.get_screenshot_as_base64() != shot
    assert before is not None
    assert "frame" in browser.find_element(By.ID, "frame-label").text


def test_play_advances_at_the_capture_rate_and_pause_stops(browser, pages):
    load(browser, pages["layout"])
    rate = browser.execute_script(
        "return JSON.parse(document.getElementById('optimark-data').textContent).frames.rate")
    assert rate == 60.0 / 24  # the built-in capture's 60 Hz, every 24th frame kept
    play = browser.find_element(By.ID, "play")
    play.click()
    t0 = time.time()
    time.sleep(2.0)
    advanced = browser.execute_script("return optimarkViewer.frame()")
    elapsed = time.time() - t0
    play.click()  # pause
    assert play.text == "Play"
    # About rate x elapsed frames (the animation ticks on the browser's frames).
    assert 1 <= advanced <= rate * (elapsed + 1)
    stopped = browser.execute_script("return optimarkViewer.frame()")
    time.sleep(1.0)
    assert browser.execute_script("return optimarkViewer.frame()") == stopped


def test_evaluate_lists_change_the_colours(browser, pages):
    log = load(browser, pages["evaluate"])
    assert [e for e in log if e["level"] in ("WARNING", "SEVERE")] == []
    method = Select(browser.find_element(By.ID, "method"))
    assert sorted(o.text for o in method.options) == ["farthest", "qr", "variance"]
    count = Select(browser.find_element(By.ID, "count"))
    assert [o.text for o in count.options] == ["K = 6", "K = 12"]

    def colours():
        return browser.execute_script("return optimarkViewer.names().map(optimarkViewer.colourOf)")

    def drawn():  # the rendered pixel at every 10th dense marker
        return [pixel(browser, xy) for xy in browser.execute_script(
            "return optimarkViewer.names().filter((n, i) => i % 10 == 0).map(optimarkViewer.screenOf)")]

    method.select_by_visible_text("farthest")
    count.select_by_visible_text("K = 6")
    a, pa = colours(), drawn()
    summary_a = browser.find_element(By.ID, "row-summary").text
    method.select_by_visible_text("variance")
    Select(browser.find_element(By.ID, "count")).select_by_visible_text("K = 12")
    b, pb = colours(), drawn()
    assert a != b
    assert sum(x != y for x, y in zip(pa, pb)) >= 3  # the face's colours changed, as drawn
    assert summary_a.startswith("farthest, K = 6")
    assert browser.find_element(By.ID, "row-summary").text.startswith("variance, K = 12")
    assert browser.find_element(By.ID, "chart").find_element(By.TAG_NAME, "svg")
    assert "mm" in browser.find_element(By.ID, "legend-hi").text

    # --driving-models: the row's three rigs (nested, as the page's errors are) in a table that
    # follows the row chosen.
    def rigs():
        rows = browser.find_element(By.ID, "driving").find_elements(By.TAG_NAME, "tr")
        return [[c.text for c in r.find_elements(By.XPATH, "./*")] for r in rows]
    b_rigs = rigs()
    assert [r[0] for r in b_rigs] == ["driving rig", "influence", "linear", "sparse"]
    assert all(float(v) > 0 for r in b_rigs[1:] for v in r[1:])
    # the linear rig's nested RMSE is the row's own nested error
    assert browser.find_element(By.ID, "row-summary").text.endswith(b_rigs[2][1] + " mm")
    method.select_by_visible_text("farthest")
    Select(browser.find_element(By.ID, "count")).select_by_visible_text("K = 6")
    assert rigs() != b_rigs


def test_influence_page_shows_the_chosen_markers_weights(browser, pages):
    log = load(browser, pages["influence"])
    assert [e for e in log if e["level"] in ("WARNING", "SEVERE")] == []
    target = Select(browser.find_element(By.ID, "target"))
    first = pages["layout_json"]["layout"][0]["name"]
    assert target.first_selected_option.text == first
    a = browser.get_screenshot_as_base64()
    target.select_by_index(5)
    assert browser.get_screenshot_as_base64() != a


def test_gaps_are_drawn_missing_never_at_zero(browser, pages):
    log = load(browser, pages["gaps"])
    assert [e for e in log if e["level"] in ("WARNING", "SEVERE")] == []
    v = "optimarkViewer"
    assert browser.execute_script(f"return {v}.frameCount") == 30
    browser.execute_script(f"{v}.setFrame(0)")
    assert browser.execute_script(f"return {v}.isDrawn('gap')")
    assert browser.execute_script(f"return {v}.drawnCount()") == 4
    browser.execute_script(f"{v}.setFrame(15)")
    assert not browser.execute_script(f"return {v}.isDrawn('gap')")
    assert browser.execute_script(f"return {v}.drawnCount()") == 3
    assert browser.execute_script(f"return {v}.screenOf('gap')") is None
    browser.execute_script(f"{v}.setFrame(20)")
    assert browser.execute_script(f"return {v}.isDrawn('gap')")


def test_the_up_control_turns_the_stage_and_the_page_says_what_it_chose(browser, pages):
    """The built-in capture has y up: chosen from the data, said on the page; the Up control
    (and setUp) turns the stage, so a marker above another on screen ends up below it."""
    load(browser, pages["layout"])
    view = browser.execute_script("return optimarkViewer.view()")
    assert view["up"] == "+y" and view["front"] == "+z" and view["automatic"]
    assert browser.execute_script("return optimarkViewer.up()") == [0, 1, 0]
    assert "largest extent is along y" in browser.find_element(By.ID, "up-reason").text
    sel = Select(browser.find_element(By.ID, "up"))
    assert sel.first_selected_option.get_attribute("value") == "+y"
    assert len(sel.options) == 6
    # The top- and bottom-most layout markers on screen swap when up is -y.
    names = [m["name"] for m in pages["layout_json"]["layout"] if "mirror_of" not in m]
    ys = {n: browser.execute_script("return optimarkViewer.screenOf(arguments[0])", n)["y"] for n in names}
    top, bottom = min(ys, key=ys.get), max(ys, key=ys.get)
    sel.select_by_value("-y")
    assert browser.execute_script("return optimarkViewer.up()") == [0, -1, 0]
    after = {n: browser.execute_script("return optimarkViewer.screenOf(arguments[0])", n)["y"] for n in (top, bottom)}
    assert after[top] > after[bottom]
    browser.execute_script("optimarkViewer.setUp('+y')")
    back = {n: browser.execute_script("return optimarkViewer.screenOf(arguments[0])", n)["y"] for n in (top, bottom)}
    assert back[top] < back[bottom]
