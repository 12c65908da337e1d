"""bench.tradeoff: the error metrics on synthetic images and a tiny sweep (32x24, 2 points)."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from bench import tradeoff as T


def test_identical_images_have_zero_error():
    img = np.random.default_rng(1).random((24, 32, 3)).astype(np.float32)
    assert T.rmse(img, img) == 0.0
    assert T.psnr(img, img) == math.inf


def test_known_offset_gives_known_rmse_and_psnr():
    a = np.full((24, 32, 3), 0.25, np.float32)
    b = a + 0.1                                       # every channel off by 0.1
    assert T.rmse(a, b) == pytest.approx(0.1, rel=1e-6)
    assert T.psnr(a, b) == pytest.approx(20.0, rel=1e-5)   # 20 log10(1 / 0.1)
    c = a.copy()
    c[0, 0, 0] += 1.0                                  # one sample of 2304 off by 1
    assert T.rmse(a, c) == pytest.approx(math.sqrt(1 / c.size), rel=1e-6)


def test_rmse_rejects_mismatched_shapes():
    with pytest.raises(ValueError):
        T.rmse(np.zeros((2, 2, 3)), np.zeros((2, 3, 3)))


def test_display_encoding_is_srgb_and_clipped():
    ci = np.array([[[0.0, 1.0, 4.0], [0.0031308, 0.18, np.nan]]], np.float32)
    d = T.to_display(ci)
    assert d.shape == (1, 2, 3) and d.dtype == np.float32
    assert d[0, 0].tolist() == pytest.approx([0.0, 1.0, 1.0])
    assert d[0, 1, 0] == pytest.approx(12.92 * 0.0031308, rel=1e-5)
    assert d[0, 1, 1] == pytest.approx(1.055 * 0.18 ** (1 / 2.4) - 0.055, rel=1e-5)
    assert d[0, 1, 2] == 0.0


def test_flip_of_identical_is_zero_and_grows_with_difference():
    pytest.importorskip("flip_evaluator")
    a = np.full((24, 32, 3), 0.5, np.float32)
    assert T.flip_mean(a, a) == pytest.approx(0.0, abs=1e-7)
    small, large = T.flip_mean(a, a + 0.05), T.flip_mean(a, a + 0.3)
    assert 0.0 < small < large <= 1.0


def test_sweep_points_vary_one_knob_from_the_base():
    pts = T.sweep_points()
    assert len(pts) == 5 + 6 + 3 + 3 + 2
    for knob, value, settings in pts:
        assert settings[knob] == value
        assert all(settings[k] == T.BASE[k] for k in T.KNOBS if k != knob)


def test_pareto_front():
    rows = [{"time_s": 1.0, "flip_mean": 0.3}, {"time_s": 2.0, "flip_mean": 0.1},
            {"time_s": 3.0, "flip_mean": 0.2}, {"time_s": 0.5, "flip_mean": 0.5}]
    assert [(r["time_s"], r["flip_mean"]) for r in T.pareto(rows)] == [(0.5, 0.5), (1.0, 0.3), (2.0, 0.1)]


def test_tiny_sweep_table(tmp_path):
    from bench.scenes import make
    from runtime.ri import parse_rib_string
    scene = parse_rib_string(make("grass", 0.01), "grass.rib")
    coarse = ("shading_rate", 4.0, {**T.BASE, "shading_rate": 4.0})
    fine = ("shading_rate", 0.5, {**T.BASE, "shading_rate": 0.5})   # = the reference settings
    result = T.sweep(scene, 32, 24, points=[coarse, fine], repeat=1, ref_samples=4, ref_rate=0.5,
                     log=None)
    rows = result["rows"]
    assert [r["value"] for r in rows] == [4.0, 0.5]
    c, f = rows
    assert c["time_s"] > 0 and f["time_s"] > 0
    assert 0 < c["micropolygons"] < f["micropolygons"]           # finer rate -> more micropolygons
    assert f["micropolygons"] == result["reference"]["micropolygons"]
    assert f["rmse"] <= 1e-6 < c["rmse"]                          # the reference settings reproduce it
    assert c["psnr_db"] == pytest.approx(20 * math.log10(1 / c["rmse"]))
    if c["flip_mean"] is not None:
        assert f["flip_mean"] < c["flip_mean"] <= 1.0
    paths = T.write_tables(result, str(tmp_path), "t")
    with open(paths[0]) as fh:
        table = list(csv.DictReader(fh))
    assert [float(r["shading_rate"]) for r in table] == [4.0, 0.5]
    with open(paths[1]) as fh:
        record = json.load(fh)
    assert record["resolution"] == [32, 24] and len(record["rows"]) == 2
    md = T.markdown(result)
    assert md.count("\n") == 3 and "| shading_rate | 4.0 |" in md
