"""The play page in a real browser: Debian's headless Chromium driven by Selenium.

A person plays a Sample episode beside the ATE-POMDP (D) robot with key presses (and one
on-screen button), doing what the simulated person does with the same seed; the robot's
moves on the page, in the recording and in the simulation's trace must agree. Skipped,
with one line, where chromium and chromium-driver are not installed (tests/conftest.py).
"""

from __future__ import annotations

import re
import shutil

import pytest
from helpers import PlayServerProcess, person_actions

from atepomdp.play.record import read_records
from atepomdp.simulation import simulate

pytestmark = [pytest.mark.browser, pytest.mark.slow]

KEYS = {"up": "ARROW_UP", "down": "ARROW_DOWN", "left": "ARROW_LEFT", "right": "ARROW_RIGHT"}


@pytest.fixture
def browser():
    """A headless Chromium (the system's, never a downloaded one)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    options.binary_location = shutil.which("chromium")
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1280,860"):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def _wait_for_step(driver, t):
    """Until the page shows step ``t`` and no request is on its way."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    def shown(d):
        body = d.find_element(By.TAG_NAME, "body")
        return body.get_attribute("data-t") == str(t) and body.get_attribute("data-busy") != "1"

    WebDriverWait(driver, 120).until(shown)


def test_a_person_plays_sample_beside_the_d_robot_in_a_browser(browser, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    trace: list[str] = []
    frame = simulate("sample", team="ate-d", episodes=1, seed=0, trace=trace)
    actions = person_actions(trace)
    record = tmp_path / "study.jsonl"
    args = ["sample", "--team", "ate-d", "--episodes", "1", "--seed", "0", "--record", str(record)]
    with PlayServerProcess(args) as server:
        browser.get(server.url)
        body = browser.find_element(By.TAG_NAME, "body")
        for t, action in enumerate(actions):
            _wait_for_step(browser, t)
            if t == 0:
                browser.find_element(By.ID, f"task-{action}").click()  # an on-screen button
            elif action in KEYS:
                body.send_keys(getattr(Keys, KEYS[action]))
            elif action in ("collect", "warn", "idle"):
                body.send_keys(Keys.SPACE)
            else:
                body.send_keys(action.lower())  # a task's letter
            if t < 2:  # the bars show the belief of the simulation's trace
                _wait_for_step(browser, t + 1)
                bars = browser.find_elements(By.CSS_SELECTOR, "#belief .bar .value")
                held = dict(re.findall(r"t\d_(\w+)_\d:([\d.]+)", trace[t]))
                expected = [f"{100 * float(held.get(task, 0)):.0f}%" for task in "ABCD"]
                assert [b.text for b in bars] == expected
        _wait_for_step(browser, len(actions))
        assert browser.find_element(By.ID, "result").is_displayed()
        metrics = browser.find_element(By.ID, "metrics").text
        rows = frame.to_dict("records")
        assert f"Total time {rows[0]['total_time']}" in metrics
        assert f"Thinking time {rows[0]['thinking']} {rows[1]['thinking']}" in metrics
        log = browser.find_element(By.ID, "log").text
        assert "it infers you do" in log
        robot_cell = server.request("/state")["robot"]["cell"]
        drawn = browser.find_element(By.ID, "robot").get_attribute("data-cell")
        assert drawn == f"{robot_cell[0]},{robot_cell[1]}"  # where the simulation has it
        assert tuple(robot_cell) == (4, 0)  # the trace's last robot move: C done at (4, 0)
        assert trace[-2].endswith(f"done at ({robot_cell[0]}, {robot_cell[1]})")
        screenshot = tmp_path / "play.png"
        assert browser.save_screenshot(str(screenshot))
        assert screenshot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (recorded,) = read_records(record)
    assert [step["trace"] for step in recorded["steps"]] == trace[:-1]
    assert [step["action"] for step in recorded["steps"]] == actions
    robot_moves = [s["turns"][1]["move"] for s in recorded["steps"] if len(s["turns"]) > 1]
    simulated_moves = [
        line.split("robot: act ")[1].split()[0].rstrip(":") if "robot: act " in line else None
        for line in trace[:-1]
        if "robot:" in line
    ]
    assert robot_moves == simulated_moves
    for field in ("tasks", "thinking", "acting", "warning", "idle", "total_time", "collisions"):
        assert [r[field] for r in recorded["metrics"]] == [r[field] for r in rows]
