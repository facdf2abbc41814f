"""Files that survive interruption: write to a temporary name beside the target, then
rename.

The final file gets the permissions a plain ``open()`` would give it (0666 less the
umask), not ``mkstemp``'s private 0600. ``os.replace`` is atomic on POSIX and Windows
when source and target are on the same file system, which a sibling temporary file
guarantees. Ctrl-C, a kill or an exception mid-write therefore leaves either the old
file or no file under the final name — never a truncated one. The temporary file is
removed when the write fails.

The temporary name is ``.<name>.<pid>.<random><suffix>``. A process killed mid-write
(SIGKILL) cannot remove its own, so every write first removes the temporary files of
the same target left by processes that no longer run on this machine: a rerun never
finds an earlier run's hidden, possibly large, leftovers beside its file.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from fsapio._fsapio import InvalidArgumentError


def _process_gone(pid: int) -> bool:
    """Whether no process ``pid`` runs here (POSIX ``kill(pid, 0)``; on Windows, where
    ``os.kill`` would terminate the process, every pid counts as running)."""
    if pid == os.getpid() or os.name != "posix":
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except (PermissionError, OSError):  # another user's process, or no kill() here
        return False
    return False


def remove_stale_temporaries(target: Path, suffix: str) -> list[Path]:
    """Removes the temporary files of ``target`` whose writing process is gone."""
    pattern = re.compile(rf"\.{re.escape(target.name)}\.(\d+)\.[A-Za-z0-9_]+{re.escape(suffix)}")
    removed: list[Path] = []
    try:
        entries = list(target.parent.iterdir())
    except OSError:
        return removed
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if match is not None and _process_gone(int(match.group(1))):
            with contextlib.suppress(OSError):
                entry.unlink()
                removed.append(entry)
    return removed


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yields a temporary path in the target's directory; on a clean exit it is renamed
    to ``path``. Use it with writers that want a file name (``np.savez``,
    ``Figure.savefig``, ``pyarrow.parquet.write_table``). ``suffix`` (default: the
    target's own) keeps writers that infer the format from the extension happy."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    suffix = target.suffix if suffix is None else suffix
    remove_stale_temporaries(target, suffix)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.{os.getpid()}.",
        suffix=suffix,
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
        raise InvalidArgumentError(f"mode must be 'w' or 'wb'; got {mode!r}")
    with atomic_path(path) as tmp:
        text = mode == "w"
        with open(
            tmp, mode, encoding=encoding if text else None, newline="" if text else None
        ) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
