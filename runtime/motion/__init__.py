"""Motion blur and depth of field (paper 5.5; Cook 1986; Apodaca 2000).

* :mod:`evaluate` -- a primitive's motion (times, per-time transforms and primitive
  variables) evaluated at any shutter time; the scene's time knots.
* :mod:`pattern` -- the fixed prototype pattern giving every subpixel one of T distinct
  (time, lens u, lens v) values.
* :mod:`render` -- the two methods: "accumulate" (the paper's: render the scene once per
  distinct value into the subpixels that have it) and "stochastic" (shade once at shutter
  open, sample micropolygons in (x, y, t, u, v) with swept, defocused bounds).
"""
