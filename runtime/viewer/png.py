"""A tiny PNG writer (RFC 2083: signature, IHDR, one zlib IDAT, IEND) for the viewer's frames."""

from __future__ import annotations

import struct
import zlib

import numpy as np


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def encode_png(rgb: np.ndarray, level: int = 1) -> bytes:
    """8-bit RGB PNG of ``rgb`` (h, w, 3) floats in [0, 1] (clipped, rounded) or uint8.
    Filter type 0 on every row; ``level`` is zlib's (1: fast, frames are re-sent often)."""
    a = np.asarray(rgb)
    if a.dtype != np.uint8:
        a = np.clip(np.nan_to_num(a.astype(np.float32), nan=0.0) * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"encode_png: expected (h, w, 3), got {a.shape}")
    h, w = a.shape[:2]
    rows = np.concatenate([np.zeros((h, 1), np.uint8), a.reshape(h, w * 3)], axis=1)
    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header)
            + _chunk(b"IDAT", zlib.compress(rows.tobytes(), level)) + _chunk(b"IEND", b""))


def frame_rgb(result, camera=None) -> np.ndarray:
    """The displayed colour of a RenderResult: its Ci (premultiplied, so over black) with
    the camera's Exposure (gain, gamma) as the image displays apply it."""
    ci = np.asarray(result.images["Ci"], np.float32)[..., :3]
    gain = float(getattr(camera, "gain", 1.0) or 1.0)
    gamma = float(getattr(camera, "gamma", 1.0) or 1.0)
    if gain != 1.0 or gamma != 1.0:
        ci = np.power(np.maximum(ci * gain, 0.0), 1.0 / gamma)
    return ci
