"""Result folders that appear whole or not at all.

A command that writes a folder of results (``fsapio run``, ``compare``, ``score``)
writes every file into a *partial* sibling, ``DIR.partial-<pid>-<random>``, and renames
it to ``DIR`` once the last file is written. An interrupted or failed command
therefore leaves either no ``DIR`` or the earlier ``DIR`` untouched — never a folder
in which the files of two runs sit side by side. ``DIR`` is refused when it already
holds files, unless ``overwrite`` is given: then the earlier folder is moved aside
(``DIR.old-<pid>-<random>``), the new one renamed into place and the earlier one
removed.

A killed process (SIGKILL, a power cut) cannot clean up after itself, so every call
first removes the partial and old siblings of ``DIR`` left by processes that no longer
run (the pid in the name is checked, on this machine). The partial folder's name is not
hidden: what a killed run leaves is visible to ``ls`` until the next run removes it.

Every result folder holds ``manifest.json``: what made the files (``identity``: the
scenario, controller(s) and seed) and each file's size and SHA-256, so that a file
taken out of its folder can be traced back to the run that wrote it.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import secrets
import shutil
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from fsapio import _fsapio
from fsapio._uninterrupted import uninterrupted

#: The sidecar naming the run of every file in a result folder.
MANIFEST_NAME = "manifest.json"
MANIFEST_FORMAT = "fsapio.results/1"

_SIBLING = re.compile(r"\.(?:partial|old)-(\d+)-[0-9a-f]{8}$")


class ResultDirError(_fsapio.FsapioError, ValueError):
    """A result folder that cannot be written (named in the message)."""


def _alive(pid: int) -> bool:
    # POSIX only: on Windows os.kill(pid, 0) would terminate the process.
    if pid == os.getpid() or os.name != "posix":
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def remove_stale_siblings(out: Path) -> list[Path]:
    """Removes ``out.partial-*`` and ``out.old-*`` folders whose process is gone;
    returns what was removed."""
    parent = out.parent if str(out.parent) else Path(".")
    removed: list[Path] = []
    if not parent.is_dir():
        return removed
    for entry in parent.iterdir():
        if not entry.name.startswith(out.name + "."):
            continue
        match = _SIBLING.fullmatch(entry.name[len(out.name) :])
        if match is None or _alive(int(match.group(1))):
            continue
        shutil.rmtree(entry, ignore_errors=True)
        removed.append(entry)
    return removed


def check_out(out: Path, overwrite: bool, argument: str = "--out") -> None:
    """Refuses an ``out`` that is empty text, a file, or a folder holding files
    (without ``overwrite``); ``ResultDirError`` names ``argument`` (the option or
    positional argument that gave ``out``)."""
    if out.name in ("", ".", ".."):
        raise ResultDirError(
            f"{argument}: expected a folder name; got {str(out)!r} (the current directory, a "
            "parent or the root is never a result folder)"
        )
    if out.exists() and not out.is_dir():
        raise ResultDirError(f"{argument}: {out} exists and is not a folder")
    if out.is_dir() and not overwrite:
        held = sorted(p.name for p in out.iterdir())
        if held:
            listed = ", ".join(held[:3]) + (", ..." if len(held) > 3 else "")
            raise ResultDirError(
                f"{argument}: {out} already holds {len(held)} files ({listed}); give "
                f"--overwrite to replace that folder, or another {argument}"
            )


def _digest(path: Path) -> str:
    sha = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest()


def write_manifest(folder: Path, identity: Mapping[str, Any]) -> Path:
    """``manifest.json``: ``identity`` and the size and SHA-256 of every file."""
    files = {
        p.name: {"bytes": p.stat().st_size, "sha256": _digest(p)}
        for p in sorted(folder.iterdir())
        if p.is_file() and p.name != MANIFEST_NAME
    }
    path = folder / MANIFEST_NAME
    text = json.dumps(
        {"format": MANIFEST_FORMAT, **identity, "files": files}, indent=2, allow_nan=False
    )
    path.write_text(text + "\n", encoding="utf-8")
    return path


@contextlib.contextmanager
def result_folder(
    out: str | os.PathLike[str],
    identity: Mapping[str, Any],
    overwrite: bool = False,
    argument: str = "--out",
) -> Iterator[Path]:
    """Yields the partial folder to write into; on a clean exit writes the manifest
    (``identity`` names the run) and renames the folder to ``out``. On an exception or
    an interrupt the partial folder is removed and ``out`` is left as it was."""
    out = Path(out)
    check_out(out, overwrite, argument)
    remove_stale_siblings(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    token = f"{os.getpid()}-{secrets.token_hex(4)}"
    partial = out.with_name(f"{out.name}.partial-{token}")
    partial.mkdir()
    try:
        yield partial
        write_manifest(partial, identity)
        with uninterrupted():  # Ctrl-C must not fall between the two renames
            _move_into_place(partial, out, token, overwrite)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise


def _move_into_place(partial: Path, out: Path, token: str, overwrite: bool) -> None:
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:  # another process filled it meanwhile
            raise ResultDirError(
                f"--out: {out} was filled by another process while this one ran; give "
                "--overwrite to replace it, or another --out"
            )
        old = out.with_name(f"{out.name}.old-{token}")
        os.rename(out, old)
        os.rename(partial, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        # An empty folder is replaced by the rename (POSIX); elsewhere remove it first.
        if out.is_dir() and os.name != "posix":
            out.rmdir()
        os.rename(partial, out)
