"""Small scenes for the session tests: named objects, a shadowed spot, a point light."""

import numpy as np

CAMERA = "Translate 0 0.2 6\nRotate -15 1 0 0"

SCENE = """
Format 48 36 1
PixelSamples 2 2
PixelFilter "box" 1 1
Projection "perspective" "fov" 40
{camera}
WorldBegin
  LightSource "ambientlight" 1 "intensity" 0.1
  LightSource "shadowspot" 2 "from" [-2 4 -3] "to" [0 0 0] "coneangle" 0.6 "intensity" {key}
      "shadowname" "key.shad" "samples" 4 "width" 1 "bias" 0.05
  LightSource "pointlight" 3 "from" [3 3 -3] "intensity" 10
  AttributeBegin
    Attribute "identifier" "name" "ball"
    Translate 0.3 0 0
    Surface "plastic" "Kd" {kd} "Ks" 0.4
    Sphere 1 -1 1 360
  AttributeEnd
  AttributeBegin
    Attribute "identifier" "name" "floor"
    Surface "matte" "Kd" 0.8
    Polygon "P" [-4 -1 -4  4 -1 -4  4 -1 4  -4 -1 4]
  AttributeEnd
WorldEnd
"""


def rib(camera=CAMERA, key=30, kd=0.5, light_from="[-2 4 -3]"):
    text = SCENE.format(camera=camera, key=key, kd=kd)
    return text.replace('"from" [-2 4 -3]', f'"from" {light_from}')


def transform(m) -> str:
    """RIB ``Transform`` of a world -> camera matrix (repr floats round-trip exactly)."""
    return "Transform [" + " ".join(repr(float(v)) for v in np.asarray(m).reshape(-1)) + "]"
