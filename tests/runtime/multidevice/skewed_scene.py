"""A scene of skewed complexity for the load-balance tests: every primitive in the top-left
quarter of the frame (many small plastic spheres), the rest of the frame empty."""

from __future__ import annotations


def skewed_rib(count: int = 7, size: tuple[int, int] = (96, 72)) -> str:
    w, h = size
    lines = [f"Format {w} {h} 1", "PixelSamples 2 2", 'PixelFilter "gaussian" 2 2',
             'Projection "perspective" "fov" 40', "Translate 0 0 6", "WorldBegin",
             'LightSource "ambientlight" 1 "intensity" 0.1',
             'LightSource "distantlight" 2 "from" [1 2 -2] "to" [0 0 0] "intensity" 0.9']
    for j in range(count):
        for i in range(count):
            x, y = -2.6 + 1.9 * i / (count - 1), 1.9 - 1.4 * j / (count - 1)
            lines += ["AttributeBegin", f"Translate {x:.4f} {y:.4f} 0",
                      f"Color [{0.3 + 0.1 * (i % 5):.2f} 0.5 {0.9 - 0.1 * (j % 5):.2f}]",
                      'Surface "plastic" "roughness" 0.1', "Sphere 0.14 -0.14 0.14 360", "AttributeEnd"]
    lines.append("WorldEnd")
    return "\n".join(lines) + "\n"


def skewed_scene(tmp_path, count: int = 7):
    from runtime.renderer import _load_scene
    path = tmp_path / "skewed.rib"
    path.write_text(skewed_rib(count))
    return _load_scene(str(path))
