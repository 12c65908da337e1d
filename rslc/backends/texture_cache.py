"""The out-of-core texture cache: a fixed pool of texel tiles behind the atlas lookup interface.

Paper section 5.2 ("Out-of-core Texture Fetch", after Peachey 1990): textures are split into
fixed-size 2D tiles; the GPU fetcher maps (map, tile) to a slot of a fixed-size tile cache
through a table; a fetch of a tile that is not cached records a request, and a CPU-side cache
manager loads the requested tiles, updates the table and the shading is resumed.  Here the
"interrupt" is the simplest correct scheme: the whole shading batch is re-run until a pass
records no request (:func:`shade_with_cache`, used by ``warp/device.run``).

A :class:`TileCache` wraps a :class:`~rslc.backends.texture_source.TextureAtlas` (the host-side
store) and is passed as ``textures=`` instead of the atlas.  An atlas level is an array in
memory or a :class:`~rslc.backends.texture_source.FileLevel` (a MIP level of a texture file,
known from its header): :meth:`TileCache.tile_data` then reads just the file tiles (``.tx``:
64 x 64; scanline files: bands of rows) that cover the requested cache tile, through a
bounded host-side LRU of decoded file tiles (``host_bytes``; ``stats["host_tile_reads"]``,
``["host_cache_hits"]``), so a render reads only the tiles its lookups miss.  Its :meth:`TileCache.buffers` are the same three kernel buffers
(``tokens``, ``header``, ``texels``, texture_source's layout) with these changes:

* A tiled level's row (texel offset, width, height) has a *negative* offset ``-(pt + 1)``:
  ``header[pt]`` is the offset ``B`` of the cache block, ``header[pt + 1 + ty * across + tx]``
  (``across = ceil(width / TILE)``, row-major tiles) the tile's slot, -1 when absent; a
  lookup sets an absent cell to -2 (``atomic_min``) so each missing tile is requested once a
  pass.  Every level of every entry is tiled (shadow maps too: their matrices stay resident
  at the start of ``texels``).
* The cache block at ``header[B]``: ``tile`` (TILE, texels per side), ``pool base`` (texel
  offset of slot 0), ``slot stride`` (``TILE * TILE * max channels`` floats), ``request
  count`` (atomically incremented by a miss; may exceed the capacity: the rest are
  re-requested next pass), ``request capacity`` R, ``pool tiles`` P, then R request cells
  (the ``header`` index of the missing tile's page cell: it decodes to (entry, level, tx,
  ty), :meth:`TileCache.tile_of`), then P "used this pass" flags (set to 1 by a hit; the
  manager's least-recently-used clock).
* ``texels``: the shadow matrices, then P slots; texel (x, y) channel c of a tile in slot k at
  ``pool base + k * stride + ((y % TILE) * TILE + x % TILE) * channels + c``.  Texels are
  copied from the atlas levels unchanged, so a hit returns the resident path's value and the
  filtering is the same code: results are identical to the resident atlas.

A batch whose working set (tiles used or requested during its passes) exceeds the pool cannot
be finished by re-running it whole; ``shade_with_cache`` then splits the batch into halves of
its grids (each re-run to completion), and a single grid that still does not fit is shaded
from the resident atlas with a RuntimeWarning (counted in ``stats["fallbacks"]``): correct, but
not memory-bounded.  Splitting a grid is not done (derivatives need whole grids).
"""

from __future__ import annotations

import warnings
from collections import OrderedDict

import numpy as np

from .texture_source import (ENTRY_STRIDE, HEADER_BASE, LEVEL_STRIDE, MATRIX_FLOATS, FileLevel, TextureAtlas,
                             TextureError)

TILE = 16
BLOCK_TILE, BLOCK_POOL_BASE, BLOCK_STRIDE, BLOCK_COUNT, BLOCK_CAPACITY, BLOCK_POOL = range(6)
BLOCK_FIELDS = 6
MAX_PASSES = 64
HOST_BYTES = 64 << 20     # default bound of the host-side LRU of decoded file tiles


class TileCache:
    """A fixed pool of ``pool_tiles`` tiles of ``tile`` x ``tile`` texels over ``atlas`` (module doc).

    Post: ``stats`` counts ``fetches`` (tiles uploaded), ``evictions``, ``passes`` (kernel
    launch sequences), ``reruns`` (passes after the first of a batch), ``requests`` (distinct
    missing tiles reported), ``batches``, ``splits`` and ``fallbacks``; for levels read from
    files (:class:`~rslc.backends.texture_source.FileLevel`), ``host_tile_reads`` (file tiles
    decoded), ``host_cache_hits`` (file tiles found in the host LRU) and ``host_evictions``.

    ``host_bytes`` bounds the host-side LRU of decoded file tiles (at least one is kept)."""

    def __init__(self, atlas: TextureAtlas, pool_tiles: int, tile: int = TILE, request_capacity: int | None = None,
                 host_bytes: int = HOST_BYTES):
        if not isinstance(atlas, TextureAtlas):
            raise TypeError(f"TileCache wraps a TextureAtlas, got {type(atlas).__name__}")
        if int(pool_tiles) < 1 or int(tile) < 1:
            raise TextureError(f"texture cache: pool_tiles and tile must be >= 1, got {pool_tiles}, {tile}")
        self.atlas, self.pool_tiles, self.tile = atlas, int(pool_tiles), int(tile)
        self.capacity = int(request_capacity) if request_capacity else max(64, 4 * self.pool_tiles)
        self.stats = dict(fetches=0, evictions=0, passes=0, reruns=0, requests=0, batches=0, splits=0, fallbacks=0,
                          host_tile_reads=0, host_cache_hits=0, host_evictions=0)
        self.host_bytes = max(0, int(host_bytes))
        self._host: OrderedDict[tuple, np.ndarray] = OrderedDict()   # FileLevel.key -> decoded file tile
        self._host_used = 0
        self._packed = None        # the atlas layout the mirrors below were built from
        self._device = {}          # device name -> (header, texels) Warp arrays (persistent pool)

    # -- layout
    def _layout(self) -> None:
        """(Re)build the host header/texels mirrors when the atlas changed (empties the pool)."""
        packed = self.atlas.layout()   # shapes and matrices only: no level is read
        if packed is self._packed:   # the atlas re-lays out (a new object) whenever it changes
            return
        header = packed.header.astype(np.int64).tolist()
        entries = list(self.atlas.entries.values())
        channels = max([e.levels[0].shape[2] for e in entries], default=1)
        self.stride = self.tile * self.tile * channels
        self.cells: dict[int, tuple[int, int, int, int]] = {}
        pages = []
        cursor = len(header)
        for k, e in enumerate(entries):
            table = header[HEADER_BASE + ENTRY_STRIDE * k + 6]
            for level, data in enumerate(e.levels):
                h, w, _ = data.shape
                across, down = -(-w // self.tile), -(-h // self.tile)
                header[table + LEVEL_STRIDE * level] = -(cursor + 1)
                page = [0] + [-1] * (across * down)   # [0]: the block offset, patched below
                for ty in range(down):
                    for tx in range(across):
                        self.cells[cursor + 1 + ty * across + tx] = (k, level, tx, ty)
                pages.append((cursor, page))
                cursor += len(page)
        block = cursor
        for start, page in pages:
            page[0] = block
            header += page
        shadows = sum(1 for e in entries if e.kind == "shadow")
        base = MATRIX_FLOATS * shadows
        header += [self.tile, base, self.stride, 0, self.capacity, self.pool_tiles]
        header += [0] * (self.capacity + self.pool_tiles)
        if len(header) >= 2 ** 31 or base + self.pool_tiles * self.stride >= 2 ** 31:
            raise TextureError("texture cache: the page tables or the pool exceed int32 offsets")
        self.block = block
        self.header = np.asarray(header, dtype=np.int32)
        self.texels = np.zeros(base + self.pool_tiles * self.stride, dtype=np.float32)
        self.texels[:base] = packed.texels[:base]
        self.resident: OrderedDict[int, int] = OrderedDict()   # page cell -> slot, least recent first
        self.free = list(range(self.pool_tiles))[::-1]
        self._packed = packed
        self._device = {}

    def tile_of(self, cell: int) -> tuple[int, int, int, int]:
        """(entry, level, tx, ty) of a page cell (a request)."""
        self._layout()
        return self.cells[cell]

    def buffers(self, strings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(tokens, header, texels): the host mirrors of the tiled layout (module doc)."""
        self._layout()
        return self.atlas.token_table(strings), self.header, self.texels

    def tile_data(self, entry: int, level: int, tx: int, ty: int) -> np.ndarray:
        """The (tile, tile, channels) texels of one tile (zero past the level's edge; no
        overlap border: tile (tx, ty) is texels [tx*tile, (tx+1)*tile) x [ty*tile, ...)).
        A file level is read file tile by file tile through the host LRU (:meth:`_file_block`)."""
        data = list(self.atlas.entries.values())[entry].levels[level]
        out = np.zeros((self.tile, self.tile, data.shape[2]), np.float32)
        if not isinstance(data, FileLevel):
            part = data[ty * self.tile:(ty + 1) * self.tile, tx * self.tile:(tx + 1) * self.tile]
            out[:part.shape[0], :part.shape[1]] = part
            return out
        h, w, _ = data.shape
        x0, y0 = tx * self.tile, ty * self.tile
        x1, y1 = min(w, x0 + self.tile), min(h, y0 + self.tile)
        fw, fh = data.tile
        for fy in range(y0 // fh, (y1 - 1) // fh + 1):
            for fx in range(x0 // fw, (x1 - 1) // fw + 1):
                block = self._file_block(data, fx, fy)
                bx, by = fx * fw, fy * fh                      # the block's first texel
                sx0, sy0 = max(x0, bx), max(y0, by)
                sx1, sy1 = min(x1, bx + block.shape[1]), min(y1, by + block.shape[0])
                out[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0] = block[sy0 - by:sy1 - by, sx0 - bx:sx1 - bx]
        return out

    def _file_block(self, level: FileLevel, fx: int, fy: int) -> np.ndarray:
        """File tile (fx, fy) of ``level``, decoded, through the bounded host LRU (paper 5.2:
        the CPU-side cache manager reads the required tiles from the disk)."""
        key = level.key(fx, fy)
        block = self._host.get(key)
        if block is not None:
            self._host.move_to_end(key)
            self.stats["host_cache_hits"] += 1
            return block
        block = level.block(fx, fy)
        self.stats["host_tile_reads"] += 1
        if not np.all(np.isfinite(block)):
            warnings.warn(f"{level.path}: level {level.miplevel} tile ({fx}, {fy}) has NaN or infinite texels; "
                          f"read as 0", RuntimeWarning, stacklevel=3)
            block = np.nan_to_num(block, nan=0.0, posinf=0.0, neginf=0.0)
        self._host[key] = block
        self._host_used += block.nbytes
        while self._host_used > self.host_bytes and len(self._host) > 1:
            _, old = self._host.popitem(last=False)
            self._host_used -= old.nbytes
            self.stats["host_evictions"] += 1
        return block

    # -- the manager
    def working_set_ok(self, working: set) -> bool:
        return len(working) <= self.pool_tiles

    def resolve(self, used_flags: np.ndarray, requested: list[int]) -> list[int]:
        """One pass's report: mark the slots used this pass most recent (LRU), then load the
        requested tiles into free or least-recently-used slots.  Returns the slots written
        (their texels in ``self.texels``); the page table in ``self.header`` is updated and
        the request count and used flags cleared."""
        owner = {slot: cell for cell, slot in self.resident.items()}
        for slot in np.flatnonzero(used_flags):
            self.resident.move_to_end(owner[int(slot)])
        written = []
        for cell in dict.fromkeys(requested):
            if cell in self.resident:
                continue
            if self.free:
                slot = self.free.pop()
            else:
                victim, slot = self.resident.popitem(last=False)
                self.header[victim] = -1
                self.stats["evictions"] += 1
            entry, level, tx, ty = self.cells[cell]
            channels = list(self.atlas.entries.values())[entry].levels[0].shape[2]
            start = int(self.header[self.block + BLOCK_POOL_BASE]) + slot * self.stride
            self.texels[start:start + self.tile * self.tile * channels] = self.tile_data(entry, level, tx, ty).reshape(-1)
            self.header[cell] = slot
            self.resident[cell] = slot
            self.stats["fetches"] += 1
            written.append(slot)
        self.stats["requests"] += len(set(requested))
        self.header[self.block + BLOCK_COUNT] = 0
        return written

    # -- Warp device arrays
    def device_arrays(self, wp, device: str, strings):
        """(tokens, header, texels) Warp arrays; the pool persists per device across runs."""
        tokens, header, texels = self.buffers(strings)
        arrays = self._device.get(str(device))
        if arrays is None:
            arrays = (wp.array(header, dtype=wp.int32, device=device), wp.array(texels, dtype=wp.float32, device=device))
            self._device[str(device)] = arrays
        else:
            arrays[0].assign(header)
        return wp.array(tokens, dtype=wp.int32, device=device), arrays[0], arrays[1]

    def device_report(self, header_array) -> tuple[np.ndarray, list[int], int]:
        """(used flags, requested cells, request count) read back from the device header after a pass."""
        b, cap, pool = self.block, self.capacity, self.pool_tiles
        tail = header_array[b:b + BLOCK_FIELDS + cap + pool].numpy()
        count = int(tail[BLOCK_COUNT])
        requests = [int(c) for c in tail[BLOCK_FIELDS:BLOCK_FIELDS + min(count, cap)]]
        return tail[BLOCK_FIELDS + cap:], requests, count

    def device_update(self, wp, device: str, written: list[int]) -> None:
        """Upload the page tables (whole header: small) and the written slots."""
        header, texels = self._device[str(device)]
        header.assign(self.header)
        base = int(self.header[self.block + BLOCK_POOL_BASE])
        for slot in written:
            start = base + slot * self.stride
            src = wp.array(self.texels[start:start + self.stride], dtype=wp.float32, device=device)
            wp.copy(texels, src, dest_offset=start, src_offset=0, count=self.stride)


def shade_with_cache(cache: TileCache, launch_pass, device_header, upload, split, resident) -> None:
    """Run ``launch_pass()`` (one full shading of the batch, its state reset first) until a
    pass records no request; ``upload(written)`` pushes the manager's changes.  When the
    batch's working set exceeds the pool, ``split()`` shades it in smaller batches (returns
    False when it cannot split: then ``resident()`` shades it from the atlas, with a warning)."""
    cache.stats["batches"] += 1
    working: set[int] = set()
    for passes in range(MAX_PASSES):
        launch_pass(passes > 0)
        cache.stats["passes"] += 1
        cache.stats["reruns"] += passes > 0
        used, requested, count = cache.device_report(device_header)
        owners = {slot: cell for cell, slot in cache.resident.items()}
        working.update(owners[int(s)] for s in np.flatnonzero(used))
        working.update(requested)
        if count == 0:
            upload(cache.resolve(used, []))
            return
        if not cache.working_set_ok(working):
            cache.resolve(used, [])
            upload([])
            break
        upload(cache.resolve(used, requested))
    if split():
        cache.stats["splits"] += 1
        return
    cache.stats["fallbacks"] += 1
    warnings.warn(f"texture cache: a grid's working set of {len(working)}+ tiles exceeds the pool of "
                  f"{cache.pool_tiles}; shading it from the resident atlas", RuntimeWarning, stacklevel=3)
    resident()


__all__ = ["TILE", "TileCache", "shade_with_cache"]
