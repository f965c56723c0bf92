"""Checkpoints: every finished chunk of a sweep on disk, resumable.

Each chunk is written atomically (:mod:`pyfric._files`); ``sweep.json``
in the directory holds the hash of the sweep's specification, so that two
different sweeps never mix, and the chunk size the directory was started
with, so that a sweep resumed with another executor (a laptop after a
cluster) cuts the same chunks and finds them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._files import atomic_write

__all__ = ["Checkpoint", "chunk_name", "META"]

META = "sweep.json"


def chunk_name(ih, r0, r1) -> str:
    return f"chunk-h{ih:04d}-r{r0:07d}-{r1:07d}.npz"


class Checkpoint:
    """The checkpoint directory of one sweep.

    ``chunk_size`` is the one given to the sweep, or None; :attr:`chunk_size`
    is then the directory's (or ``default_chunk_size`` for a new directory).
    """

    def __init__(self, directory, spec, chunk_size, default_chunk_size):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.digest = spec.digest()
        meta = self.dir / META
        stored_size = None
        if meta.exists():
            try:
                stored = json.loads(meta.read_text())
                digest = stored["digest"]
                stored_size = stored.get("chunk_size")
            except (ValueError, KeyError, TypeError):
                raise ValueError(
                    f"checkpoint directory {self.dir} has an unreadable {META}; "
                    "remove it or choose another directory"
                ) from None
            if digest != self.digest:
                raise ValueError(
                    f"checkpoint directory {self.dir} holds a different sweep "
                    f"(arguments hash {digest[:12]}, this sweep {self.digest[:12]}); "
                    "choose another directory"
                )
            if not (isinstance(stored_size, int) and stored_size >= 1):
                stored_size = None  # written before chunk sizes were recorded
            self.chunk_size = chunk_size or stored_size or default_chunk_size
        else:
            self.chunk_size = chunk_size or default_chunk_size
            payload = {"digest": self.digest, "chunk_size": self.chunk_size,
                       "spec": spec.canonical()}
            atomic_write(meta, lambda fh: fh.write(
                json.dumps(payload, indent=1, sort_keys=True).encode()))

    def load(self, ih, r0, r1, names, shape):
        path = self.dir / chunk_name(ih, r0, r1)
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                if str(data["digest"]) != self.digest:
                    return None
                out = {name: np.array(data[name]) for name in names}
        except Exception:  # noqa: BLE001 - unreadable: recompute
            return None
        if any(a.shape != shape for a in out.values()):
            return None
        return out

    def save(self, ih, r0, r1, result):
        path = self.dir / chunk_name(ih, r0, r1)
        atomic_write(path, lambda fh: np.savez(fh, digest=np.array(self.digest), **result))
