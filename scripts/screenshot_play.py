"""Take the README's picture of the play page: Sample beside the ATE-POMDP (D) robot, a
few steps into an episode, in Debian's headless Chromium (chromium, chromium-driver and
the selenium package, as for the browser tests):

    .venv/bin/python scripts/screenshot_play.py docs/images/play.png
"""

from __future__ import annotations

import argparse
import shutil
import threading
from pathlib import Path

from atepomdp import _io, layouts
from atepomdp.behaviours import learn_behaviours
from atepomdp.play.server import PlayServer
from atepomdp.play.session import PlaySession
from atepomdp.simulation.loop import SimulationConfig

#: the person's first steps: select D, walk right twice, then down (the robot indicates D)
STEPS = ("D", "right", "right", "down", "down")


def main() -> None:
    """Serve a session in this process, play its first steps, save the page as PNG."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="the PNG file to write")
    out = parser.parse_args().out
    layout = layouts.load("sample")
    session = PlaySession(
        layout, SimulationConfig(team="ate-d", episodes=3), learn_behaviours(layout)
    )
    server = PlayServer(session, "127.0.0.1", 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    options = Options()
    options.binary_location = shutil.which("chromium")
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1100,900"):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    try:
        driver.get(server.url)
        body = driver.find_element(By.TAG_NAME, "body")
        for t, action in enumerate(STEPS):
            WebDriverWait(driver, 60).until(
                lambda d, t=t: (
                    body.get_attribute("data-t") == str(t)
                    and body.get_attribute("data-busy") != "1"
                )
            )
            driver.execute_script("act(arguments[0])", action)
        WebDriverWait(driver, 60).until(lambda d: body.get_attribute("data-t") == str(len(STEPS)))
        _io.write_bytes(out, driver.get_screenshot_as_png())
    finally:
        driver.quit()
        server.shutdown()
        server.server_close()
    print(out)


if __name__ == "__main__":
    main()
