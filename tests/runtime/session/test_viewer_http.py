"""The viewer's HTTP endpoints (starlette TestClient): every endpoint, and bad requests answer
400 with a message while the server goes on serving."""

import json
import struct
import zlib

import numpy as np
import pytest

pytest.importorskip("starlette", reason="the viewer extra (starlette) is not installed")
pytest.importorskip("httpx", reason="starlette's TestClient needs httpx")
from starlette.testclient import TestClient  # noqa: E402

from runtime.session import Session  # noqa: E402
from runtime.viewer import create_app  # noqa: E402
from runtime.viewer.png import encode_png  # noqa: E402
from tests.runtime.session.session_scenes import rib  # noqa: E402


def decode_png(data: bytes) -> np.ndarray:
    """The RGB pixels of an 8-bit, filter-0 PNG (what encode_png writes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, size = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if kind == b"IHDR":
            size = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h = size
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    assert not rows[:, 0].any()
    return rows[:, 1:].reshape(h, w, 3)


def test_png_round_trip():
    rgb = np.random.default_rng(1).random((5, 7, 3))
    assert np.array_equal(decode_png(encode_png(rgb)), np.round(rgb * 255).astype(np.uint8))


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    path = tmp_path_factory.mktemp("viewer") / "scene.rib"
    path.write_text(rib())
    app = create_app(Session(str(path)), progressive=True)
    with TestClient(app) as c:
        c.viewer = app.state.viewer
        c.viewer.wait()
        yield c


def frame(client, version=None):
    client.viewer.wait(version)
    r = client.get("/frame.png")
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    return decode_png(r.content)


def test_page_and_params(client):
    r = client.get("/")
    assert r.status_code == 200 and "text/html" in r.headers["content-type"] and "/frame.png" in r.text
    params = client.get("/params").json()
    assert [l["handle"] for l in params["lights"]] == [1, 2, 3]
    assert {s["object"] for s in params["surfaces"]} == {"ball", "floor"}
    assert params["camera"]["resolution"] == [48, 36] and len(params["camera"]["world_to_camera"]) == 16


def test_status_and_frame(client):
    image = frame(client)
    assert image.shape == (36, 48, 3) and image.max() > 0
    status = client.get("/status").json()
    assert status["final"] and status["samples"] == 2 and status["frame_ms"] > 0 and status["error"] is None


@pytest.mark.parametrize("edit", [
    {"camera": {"orbit": [15, 5]}}, {"camera": {"pan": [0.2, 0.1]}}, {"camera": {"zoom": 1.2}},
    {"camera": {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 6.5, 1]}},
    {"light": {"handle": 2, "params": {"intensity": 60}}},
    {"light": {"handle": 3, "params": {"lightcolor": [1, 0.2, 0.2]}}},
    {"surface": {"object": "ball", "params": {"Kd": 0.95, "specularcolor": [0, 1, 0]}}},
    {"surface": {"object": 1, "params": {"Kd": 0.2}}},
])
def test_edits_change_the_frame(client, edit):
    before = frame(client)
    r = client.post("/edit", content=json.dumps(edit))
    assert r.status_code == 200, r.text
    assert r.json()["ok"]
    after = frame(client, r.json()["version"])
    assert not np.array_equal(before, after)
    assert client.viewer.frame["version"] == r.json()["version"]


@pytest.mark.parametrize("body, message", [
    ("{not json", "bad JSON"),
    ("[1, 2]", "JSON object"),
    ('{"lens": {}}', "unknown edit"),
    ('{"camera": {"spin": [1, 2]}}', "orbit"),
    ('{"camera": {"orbit": "left"}}', "two numbers"),
    ('{"camera": {"zoom": -1}}', "positive"),
    ('{"camera": {"matrix": [1, 2]}}', "16 numbers"),
    ('{"light": {"handle": 42, "params": {"intensity": 1}}}', "unknown light handle 42"),
    ('{"light": {"handle": 2, "params": {"brightness": 1}}}', 'no parameter \\"brightness\\"'),
    ('{"light": {"handle": 2, "params": {"intensity": [1, 2]}}}', "needs 1 number"),
    ('{"light": {"handle": 2}}', "params"),
    ('{"surface": {"object": "teapot", "params": {"Kd": 1}}}', "unknown object"),
    ('{"surface": {"object": "ball", "params": {"Kd": null}}}', "needs numbers"),
])
def test_bad_edits_are_400_and_the_server_goes_on(client, body, message):
    version = client.viewer.version
    r = client.post("/edit", content=body)
    assert r.status_code == 400
    assert message in r.text
    assert client.viewer.version == version
    assert client.get("/status").status_code == 200
    assert client.get("/frame.png").status_code == 200


def test_progressive_preview_then_final(client):
    seen = []
    viewer = client.viewer
    version = client.post("/edit", json={"camera": {"orbit": [5, 0]}}).json()["version"]
    preview = viewer.wait(version, final=False)
    seen.append(preview["samples"])
    final = viewer.wait(version, final=True)
    assert final["samples"] == 2 and final["final"]
    assert preview["samples"] in (1, 2)
    assert viewer.session.stats["renders"] >= 2


def test_view_command_reports_a_missing_scene(tmp_path, capsys):
    from runtime.cli import main
    assert main(["view", str(tmp_path / "missing.rib")]) == 1
    assert "missing.rib" in capsys.readouterr().err
