"""End to end in headless Chromium (Debian's chromium driven by playwright): load the page,
drag on the image to orbit and move a light slider; each changes the frame shown."""

import json
import shutil
import socket
import threading
import time
import urllib.request

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None:
    pytest.skip("no system chromium (apt-get install -y chromium)", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright)")
uvicorn = pytest.importorskip("uvicorn", reason="the viewer extra (uvicorn) is not installed")

from runtime.session import Session  # noqa: E402
from runtime.viewer import create_app  # noqa: E402
from tests.runtime.session.session_scenes import rib  # noqa: E402


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    path = tmp_path_factory.mktemp("browser") / "scene.rib"
    path.write_text(rib())
    app = create_app(Session(str(path)))
    port = _free_port()
    srv = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 60
    while not srv.started:
        assert time.monotonic() < deadline, "the viewer server did not start"
        time.sleep(0.05)
    app.state.viewer.wait()
    yield f"http://127.0.0.1:{port}", app.state.viewer
    srv.should_exit = True
    thread.join(timeout=30)


@pytest.fixture(scope="module")
def page(server):
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True,
                                     args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
        page = browser.new_page()
        page.goto(server[0] + "/")
        yield page
        browser.close()


def _png(url: str) -> bytes:
    with urllib.request.urlopen(url + "/frame.png") as r:
        return r.read()


def _shown_after(page, viewer, edits_before: int) -> bytes:
    """Wait until the page shows the final frame of an edit after ``edits_before``; its PNG."""
    deadline = time.monotonic() + 120
    while viewer.version <= edits_before:
        assert time.monotonic() < deadline, "the page sent no edit"
        time.sleep(0.02)
    # A drag sends several moves: wait until no further edit arrives, then for its frame
    # (taking the first version seen raced the later moves' frames).
    seen = viewer.version
    while True:
        frame = viewer.wait(seen)
        time.sleep(0.3)
        if viewer.version == seen:
            break
        seen = viewer.version
        assert time.monotonic() < deadline, "the edits never settled"
    page.wait_for_function("v => Number(document.getElementById('frame').dataset.loaded) >= v",
                           arg=frame["version"], timeout=120_000)
    return frame["png"]


def test_page_shows_the_frame(page, server):
    url, viewer = server
    page.wait_for_function("document.getElementById('frame').dataset.loaded !== undefined", timeout=120_000)
    assert page.evaluate("document.getElementById('frame').naturalWidth") == 48
    page.wait_for_function("document.getElementById('info').textContent.includes('fps')", timeout=30_000)


def test_drag_orbits(page, server):
    url, viewer = server
    before, edits = _png(url), viewer.version
    box = page.locator("#frame").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 30, y + 5, steps=5)
    page.mouse.up()
    after = _shown_after(page, viewer, edits)
    assert after != before and _png(url) == after
    assert "orbit" not in json.dumps(viewer.frame.get("error") or "")


def test_slider_changes_the_light(page, server):
    url, viewer = server
    before, edits = _png(url), viewer.version
    slider = page.locator('input[data-key="light:2:intensity"]')
    slider.wait_for(timeout=30_000)
    box = slider.bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.95, box["y"] + box["height"] / 2)
    after = _shown_after(page, viewer, edits)
    assert after != before
    spot = viewer.session.scene.lights[1]
    assert float(spot.shader.params["intensity"].values.reshape(-1)[0]) > 30
