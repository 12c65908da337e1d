"""Ants (paper Fig. 7): 100 instances of one ant model on a wooden ground, 640x480, 13x13.

One ``ObjectBegin`` ant: head, thorax and abdomen as spheres, a bicubic-patch (bilinear
surface of revolution) waist, eyes, six legs of two cylinders each and two cubic-curve
antennae (~30 primitives).  ``100 * scale`` ``ObjectInstance`` s on a jittered grid, each with
its own transform and colour; 6 lights (ambient, 3 spotlights, 2 pointlights); ``shinymetal``
ants and a ``wood`` ground (the 144-line corpus shader; the paper's is 132 lines).  The
paper renders depth of field by accumulation (section 5.5); ``make(dof=True)`` adds it
(``DepthOfField`` focused on the middle row of ants); the default output has none.
"""

from __future__ import annotations

import math

import numpy as np

from bench.scenes import count, floats, header

PAPER = {"resolution": (640, 480), "samples": 13, "lights": 6, "ants": 100}


def _leg(side: int, k: int) -> str:
    """One leg: a femur and a tibia cylinder (z axis) placed on the thorax."""
    yaw = side * (50 - 50 * k)          # front legs forward, back legs backward
    return (f'    TransformBegin\n    Translate 0 0.05 {0.15 * (k - 1):.3f}\n'
            f'    Rotate {90 * side + yaw} 0 1 0\n    Rotate -30 1 0 0\n'
            f'    Cylinder 0.025 0 0.45 360\n    Translate 0 0 0.45\n    Rotate 80 1 0 0\n'
            f'    Cylinder 0.02 0 0.5 360\n    TransformEnd\n')


def ant_object(handle: int = 1) -> str:
    """The ant model (metres of an ant of length ~2.2, y up, facing +z)."""
    waist = np.array([[[r * c, 0.0, z], [r * c, r * s, z], [r * -s * 0 + r * c * 0, r, z],
                       [-r * c, r * s, z]] for r, z in ((0.08, -0.3), (0.05, -0.4),
                                                         (0.05, -0.5), (0.09, -0.6))
                      for c, s in [(1.0, 0.5)]])
    antenna = np.array([[[0.05, 0.1, 0.75], [0.3, 0.5, 0.9], [0.4, 0.6, 1.2], [0.45, 0.4, 1.4]],
                        [[-0.05, 0.1, 0.75], [-0.3, 0.5, 0.9], [-0.4, 0.6, 1.2], [-0.45, 0.4, 1.4]]])
    legs = "".join(_leg(side, k) for side in (1, -1) for k in range(3))
    return (f'ObjectBegin {handle}\n'
            '  AttributeBegin\n'
            '    TransformBegin\n    Translate 0 0.1 0.6\n    Scale 1 0.85 1.1\n'
            '    Sphere 0.2 -0.2 0.2 360\n    TransformEnd\n'                       # head
            '    TransformBegin\n    Translate 0.12 0.18 0.72\n    Sphere 0.06 -0.06 0.06 360\n'
            '    Translate -0.24 0 0\n    Sphere 0.06 -0.06 0.06 360\n    TransformEnd\n'  # eyes
            '    TransformBegin\n    Translate 0 0.05 0\n    Scale 0.8 0.7 1.5\n'
            '    Sphere 0.22 -0.22 0.22 360\n    TransformEnd\n'                      # thorax
            '    TransformBegin\n    Translate 0 0.15 -1.0\n    Scale 1 0.85 1.3\n'
            '    Sphere 0.38 -0.38 0.38 360\n    TransformEnd\n'                      # abdomen
            f'    Patch "bicubic" "P" [{floats(waist)}]\n'                            # waist
            + legs +
            '    Basis "bezier" 3 "bezier" 3\n'
            f'    Curves "cubic" [4 4] "nonperiodic" "P" [{floats(antenna)}] "constantwidth" 0.02\n'
            '  AttributeEnd\nObjectEnd\n')


def make(scale: float = 1.0, seed: int = 4, dof: bool = False) -> str:
    rng = np.random.default_rng(seed)
    n = count(PAPER["ants"], scale)
    w, h = PAPER["resolution"]
    side = math.ceil(math.sqrt(n))
    placed = []
    for i in range(n):
        gx, gz = i % side, i // side
        x = (gx - (side - 1) / 2) * 2.6 + rng.uniform(-0.5, 0.5)
        z = gz * 2.6 + rng.uniform(-0.5, 0.5)
        c = 0.25 + 0.35 * rng.random(3)
        placed.append(f'  AttributeBegin\n  Translate {x:.3f} 0.45 {z:.3f}\n'
                      f'  Rotate {rng.uniform(0, 360):.1f} 0 1 0\n'
                      f'  Color [{c[0]:.3f} {c[1] * 0.5:.3f} {c[2] * 0.3:.3f}]\n'
                      '  ObjectInstance 1\n  AttributeEnd\n')
    depth = side * 2.6
    # Camera: far enough back (and up) to see the side x side field of ants.
    dist = 2.0 + 1.6 * depth
    cam = f"Translate 0 0 {dist:.2f}\nRotate -35 1 0 0\nTranslate 0 0 {-depth / 2:.2f}"
    ground = 1.5 * depth + 4
    if dof:     # focus on the middle of the field (camera distance to the field's centre)
        focus = math.hypot(dist, 0.0)
        cam = f"DepthOfField 4 {0.08 * focus:.3f} {focus:.2f}\n" + cam
    return (header(w, h, PAPER["samples"], scale, 40, cam) + 'WorldBegin\n'
            '  LightSource "ambientlight" 1 "intensity" 0.15\n'
            f'  LightSource "spotlight" 2 "from" [{-depth:.2f} {depth:.2f} {-depth / 2:.2f}] '
            f'"to" [0 0 {depth / 2:.2f}] "intensity" {6 * depth * depth:.1f} "float coneangle" 0.7\n'
            f'  LightSource "spotlight" 3 "from" [{depth:.2f} {depth:.2f} 0] '
            f'"to" [0 0 {depth / 2:.2f}] "intensity" {4 * depth * depth:.1f} "float coneangle" 0.7\n'
            f'  LightSource "spotlight" 4 "from" [0 {depth:.2f} {depth * 1.5:.2f}] '
            f'"to" [0 0 {depth / 2:.2f}] "intensity" {3 * depth * depth:.1f} "float coneangle" 0.6\n'
            f'  LightSource "pointlight" 5 "from" [0 3 {depth / 2:.2f}] "intensity" 8\n'
            f'  LightSource "pointlight" 6 "from" [2 2 -2] "intensity" 4\n'
            '  Surface "shinymetal" "float Ks" 0.5 "float Kr" 0.2\n'
            + ant_object(1) + "".join(placed) +
            '  AttributeBegin\n  Color [0.6 0.45 0.3]\n  Surface "wood" "float ringscale" 4\n'
            f'  Polygon "P" [{-ground} 0 {-ground}  {ground} 0 {-ground}  {ground} 0 {ground}  '
            f'{-ground} 0 {ground}]\n  AttributeEnd\nWorldEnd\n')
