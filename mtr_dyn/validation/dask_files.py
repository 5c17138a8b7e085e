"""The worker plugin that puts a run's temporary files on every dask worker.

``check`` writes the textbook arms as URDF into a temporary folder of the machine it
runs on; a worker on another machine has no such file. The plugin writes each file
at the same path (so the rows, which name it, are the same), on each worker where it
is absent, and removes the files it wrote when the run unregisters it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

from mtr_dyn.errors import MtrDynError


class ShippedFiles(WorkerPlugin):
    """Files (path -> bytes) written on each worker where they are absent."""

    def __init__(self, files: dict[str, bytes]) -> None:
        self.files = dict(files)
        self.written: list[str] = []

    def setup(self, worker: Any = None) -> None:
        for path, data in self.files.items():
            p = Path(path)
            if p.is_file():
                if p.read_bytes() != data:
                    raise MtrDynError(f"{path}: this worker has a different file there")
                continue
            p.parent.mkdir(parents=True, exist_ok=True)
            part = p.with_name(f".{p.name}.{os.getpid()}.part")
            part.write_bytes(data)
            os.replace(part, p)  # atomic: another worker process on the host sees all or none
            self.written.append(path)

    def teardown(self, worker: Any = None) -> None:
        for path in self.written:
            Path(path).unlink(missing_ok=True)
        self.written = []
