"""The multi-GPU work-stealing scheduler (paper 6, Listing 4; Blumofe and Leiserson 1995).

One CPU scheduling thread manages each device.  Every thread owns a DFS stack of pending
regions (a region is a rectangle and its BSP path: the only thing that ever travels between
devices).  A thread pops the *top* of its own stack; when its stack is empty it steals the
*bottom* of another thread's stack (the oldest, hence largest, pending region) and, since
every device holds the complete record list, recomputes the stolen region's records itself
(``primInQuad``).  A popped region is

* split by BSP (the middle of its longer axis, the half with fewer records on top, so it is
  processed first: DFS) when it does not fit the device's free memory minus the reserve C
  (the dicing scheduler, Listing 1), or when it fits but holds more than ``n_min`` records
  while another device's stack is empty (the adaptive load-balancing split of paper 6);
* otherwise dispatched: the device renders it and its pixels are pasted into the host image
  under a lock (the only gather).

The render is done when every stack is empty and no thread holds a region.  Buckets (the
static baseline) are pushed whole onto the first stack and never split; they are stolen the
same way.

The scheduler is independent of what a device does: each device is a :class:`DeviceWork`
(its records' widened bounds, a memory test, a ``render(region) -> pixels``), so the policy
is tested with fake devices and used with :class:`runtime.scheduled.RegionPlan` ones.
"""

from __future__ import annotations

import contextlib
import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from runtime.schedulers.regions import Region, RegionTooLarge, bsp_split, overlapping


class DeviceWork(Protocol):
    """What the scheduler needs of one device.  Optional: ``bind_thread()``, a context
    manager entered by the device's scheduling thread for its lifetime."""

    device: str
    bounds: np.ndarray          # (n, 4) every record's widened raster bound (the complete list)

    def region_bytes(self, rect, records) -> int: ...       # memoryUse(r, l)
    def free_bytes(self) -> int: ...                          # memoryFree() - C
    def render(self, region: Region) -> dict: ...             # pixels (h, w, c) of the region


@dataclass
class Task:
    """A pending region: the rectangle ``(x0, x1, y0, y1)`` and its BSP path; ``records``
    are the owner's primInQuad (dropped when the region is stolen: the thief recomputes
    them from its own complete list); ``fixed`` regions (buckets) are never split."""

    rect: tuple[int, int, int, int]
    path: tuple[int, ...] = ()
    records: np.ndarray | None = None
    fixed: bool = False


@dataclass
class DeviceStats:
    """Per device: regions dispatched (and of them rendered, i.e. with records), regions
    stolen by this device, adaptive n_min splits and memory splits, records diced, the
    largest dispatched estimate (bytes), and the
    seconds spent holding a region (``busy_s``) versus waiting (``idle_s``)."""

    device: str
    regions: int = 0
    rendered: int = 0
    steals: int = 0
    balance_splits: int = 0
    memory_splits: int = 0
    records: int = 0
    largest_estimate: int = 0
    busy_s: float = 0.0
    idle_s: float = 0.0


@dataclass
class WorkStealing:
    """Listing 4 over ``works`` (one per device, in the order of the device list).

    ``n_min``: the record-count threshold of the adaptive split (None: half the records
    per device, at least 16: two or more regions per device when all are idle -- every
    region re-dices and re-shades the records crossing its edges and pays the per-launch
    costs again, so finer splits only pay on frames with much work per record).  ``on_pixels(rect, pixels)`` is called under the
    gather lock for every rendered region."""

    works: list
    on_pixels: Callable[[tuple, dict], None]
    n_min: int | None = None
    stats: list = field(init=False)

    def __post_init__(self) -> None:
        if not self.works:
            raise ValueError("work stealing: no devices")
        self.stats = [DeviceStats(w.device) for w in self.works]
        self._stacks: list[list[Task]] = [[] for _ in self.works]
        self._cond = threading.Condition()
        self._gather = threading.Lock()
        self._active = 0
        self._error: BaseException | None = None
        if self.n_min is None:
            total = int(self.works[0].bounds.shape[0])
            self.n_min = max(16, -(-total // (2 * len(self.works))))

    # -- public --------------------------------------------------------------------------

    def run(self, tasks: list[Task]) -> list[DeviceStats]:
        """Push ``tasks`` onto the first device's stack (the first task on top) and run one
        scheduling thread per device until every region is rendered.  Re-raises the first
        error of any thread (the others stop at their next pop)."""
        self._stacks[0].extend(reversed(tasks))
        threads = [threading.Thread(target=self._thread, args=(i,), name=f"renderants-{w.device}-{i}",
                                    daemon=True) for i, w in enumerate(self.works)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        if self._error is not None:
            raise self._error
        return self.stats

    # -- one scheduling thread -----------------------------------------------------------

    def _thread(self, i: int) -> None:
        bind = getattr(self.works[i], "bind_thread", None)       # e.g. the device's CUDA context
        try:
            with bind() if bind is not None else contextlib.nullcontext():
                self._loop(i)
        except BaseException as error:  # noqa: BLE001 - handed to run(), which re-raises it
            with self._cond:
                if self._error is None:
                    self._error = error
                self._cond.notify_all()

    def _loop(self, i: int) -> None:
        while True:
            task = self._next(i)
            if task is None:
                return
            t0 = time.perf_counter()
            try:
                self._process(i, task)
            finally:
                self.stats[i].busy_s += time.perf_counter() - t0
                with self._cond:
                    self._active -= 1
                    self._cond.notify_all()

    def _next(self, i: int) -> Task | None:
        """Pop the own stack's top, else steal another stack's bottom, else wait; None
        once every stack is empty and no thread holds a region (or after an error)."""
        t0 = time.perf_counter()
        with self._cond:
            try:
                while True:
                    if self._error is not None:
                        return None
                    if self._stacks[i]:
                        self._active += 1
                        return self._stacks[i].pop()
                    victim = self._victim(i)
                    if victim is not None:
                        task = self._stacks[victim].pop(0)
                        task.records = None          # only the region description travels
                        self.stats[i].steals += 1
                        self._active += 1
                        return task
                    if self._active == 0:
                        self._cond.notify_all()
                        return None
                    self._cond.wait()
            finally:
                self.stats[i].idle_s += time.perf_counter() - t0

    def _victim(self, i: int) -> int | None:
        """The other device whose stack bottom is the largest pending region (most records
        known, else the largest area); round-robin order from ``i + 1`` breaks ties."""
        n, best, key = len(self._stacks), None, None
        for k in range(1, n):
            j = (i + k) % n
            if self._stacks[j]:
                bottom = self._stacks[j][0]
                x0, x1, y0, y1 = bottom.rect
                size = (x1 - x0) * (y1 - y0)
                if key is None or size > key:
                    best, key = j, size
        return best

    def _others_idle(self, i: int) -> bool:
        return any(not s for j, s in enumerate(self._stacks) if j != i)

    def _process(self, i: int, task: Task) -> None:
        work, rect = self.works[i], task.rect
        records = task.records
        if records is None:
            records = np.flatnonzero(overlapping(work.bounds, *rect)).astype(np.int64)
        need = int(work.region_bytes(rect, records))
        budget = int(work.free_bytes())
        one_pixel = rect[1] - rect[0] == 1 and rect[3] - rect[2] == 1
        if not task.fixed and not one_pixel:
            if need > budget:
                self.stats[i].memory_splits += 1
                return self._split(i, task, records)
            with self._cond:
                balance = records.size > self.n_min and self._others_idle(i)
            if balance:
                self.stats[i].balance_splits += 1
                return self._split(i, task, records)
        if need > budget and not task.fixed:
            raise RegionTooLarge(
                f"dicing: pixel ({rect[0]}, {rect[2]}) needs {need} bytes ({records.size} records) on "
                f"{work.device} but the budget is {budget} bytes; raise the memory limit")
        self.stats[i].regions += 1
        self.stats[i].largest_estimate = max(self.stats[i].largest_estimate, need)
        if records.size == 0:
            return
        region = Region(*rect, records=records, bytes=need, path=task.path)
        pixels = work.render(region)
        self.stats[i].rendered += 1
        self.stats[i].records += int(records.size)
        with self._gather:
            self.on_pixels(rect, pixels)

    def _split(self, i: int, task: Task, records: np.ndarray) -> None:
        """BSPSplit: both halves pushed, the one with fewer records on top (processed next
        by this device), the larger at the bottom side (where thieves take from)."""
        halves = bsp_split(*task.rect)
        bounds = self.works[i].bounds[records]
        subs = [records[overlapping(bounds, *h)] for h in halves]
        order = (0, 1) if subs[0].size <= subs[1].size else (1, 0)
        with self._cond:
            for k in reversed(order):
                self._stacks[i].append(Task(halves[k], task.path + (k,), subs[k]))
            self._cond.notify_all()
