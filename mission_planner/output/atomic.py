"""Files written so that a failed run never leaves a half-written or clobbered output."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path as FilePath

from mission_planner.errors import InvalidOption

__all__ = ["OutputSet", "write_atomic"]


def write_atomic(path: str | os.PathLike[str], data: bytes | str) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it into place."""
    target = FilePath(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would hide outputs from other users
        os.replace(tmp, target)
    except BaseException:
        FilePath(tmp).unlink(missing_ok=True)
        raise


class OutputSet:
    """Collect every output of a run in memory, then write them all, or none.

    Nothing is written before ``commit``; existing files are refused unless ``overwrite``, so a
    user's earlier results survive a rerun they did not ask to replace.
    """

    def __init__(self, out_dir: str | os.PathLike[str], *, overwrite: bool = False) -> None:
        self.out_dir = FilePath(out_dir)
        self.overwrite = overwrite
        self._files: dict[str, bytes] = {}

    def add(self, name: str, data: bytes | str) -> None:
        self._files[name] = data.encode("utf-8") if isinstance(data, str) else data

    @property
    def names(self) -> list[str]:
        return list(self._files)

    def check_free(self) -> None:
        """Raise before any work is written if an output would replace an existing file."""
        if self.overwrite:
            return
        taken = [n for n in self._files if (self.out_dir / n).exists()]
        if taken:
            raise InvalidOption(
                f"{self.out_dir}: would overwrite {', '.join(sorted(taken))}; "
                "choose another --out or pass --overwrite"
            )

    def commit(self) -> list[FilePath]:
        self.check_free()
        if self.out_dir.exists() and not self.out_dir.is_dir():
            raise InvalidOption(f"--out {self.out_dir} exists and is not a directory")
        written = []
        for name, data in self._files.items():
            write_atomic(self.out_dir / name, data)
            written.append(self.out_dir / name)
        return written
