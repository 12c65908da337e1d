"""Rendering beyond one device (paper 6; Blumofe and Leiserson 1995 work stealing).

* :mod:`.steal` -- the multi-GPU scheduler of Listing 4: one scheduling thread and one DFS
  stack of regions per device, idle devices steal the bottom of another's stack, adaptive
  ``n_min`` splitting;
* :mod:`.render` -- a frame on several devices (``runtime.render(scene, device="cpu,cpu")``,
  ``renderants --device cuda:0,cuda:1``), each with the complete record list and its own
  Frame, pixels gathered on the host;
* :mod:`.ray_cluster` -- screen regions of a frame, and whole frames of a sequence, as Ray
  tasks on a cluster (``renderants --ray ADDRESS``), retried when a worker dies.
"""

from .render import parse_devices, render_multidevice
from .steal import DeviceStats, Task, WorkStealing

__all__ = ["parse_devices", "render_multidevice", "DeviceStats", "Task", "WorkStealing"]
