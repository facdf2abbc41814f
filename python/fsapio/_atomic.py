"""Files that survive interruption: write to a temporary name beside the target, then
rename.

The final file gets the permissions a plain ``open()`` would give it (0666 less the
umask), not ``mkstemp``'s private 0600. ``os.replace`` is atomic on POSIX and Windows
when source and target are on the same file system, which a sibling temporary file
guarantees. Ctrl-C, a kill or an exception mid-write therefore leaves either the old
file or no file under the final name — never a truncated one. The temporary file is
removed when the write fails.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yields a temporary path in the target's directory; on a clean exit it is renamed
    to ``path``. Use it with writers that want a file name (``np.savez``,
    ``Figure.savefig``, ``pyarrow.parquet.write_table``). ``suffix`` (default: the
    target's own) keeps writers that infer the format from the extension happy."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.",
        suffix=target.suffix if suffix is None else suffix,
        dir=target.parent,
    )
    os.close(fd)
    tmp_path = Path(tmp)
    # mkstemp creates the file 0600; give it the permissions open() would have given.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "w", encoding: str | None = "utf-8"
) -> Iterator[IO]:
    """``open(path, mode)`` whose content appears under ``path`` only once the block
    finishes without an exception. ``mode`` is ``"w"`` (text) or ``"wb"`` (binary)."""
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb'; got {mode!r}")
    with atomic_path(path) as tmp:
        text = mode == "w"
        with open(
            tmp, mode, encoding=encoding if text else None, newline="" if text else None
        ) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
