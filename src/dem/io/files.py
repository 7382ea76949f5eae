"""Writing files that cannot be half-written: atomic saves and early checks of
output paths (a run checks where it will write before it starts).

A file is written to a temporary name in the same folder (``.<name>.<pid>.tmp``:
hidden, and matched by no ``*.npz`` glob) and renamed over the target when
complete, so a reader sees either the old file or the new one, never a part;
a failure (a full disk, a kill) leaves the target as it was. Errors name the
requested path, not the temporary one.
"""
from __future__ import annotations

import os
import pathlib

import numpy as np

__all__ = ["atomic_savez", "check_writable_dir", "check_file_target", "is_temporary"]

TMP_SUFFIX = ".tmp"


def temporary_name(final: pathlib.Path) -> pathlib.Path:
    """The temporary file a save of ``final`` writes first (same folder, hidden)."""
    return final.with_name(f".{final.name}.{os.getpid()}{TMP_SUFFIX}")


def is_temporary(path) -> bool:
    """Whether ``path`` names a writer's temporary file: a hidden file (this
    module's ``.<name>.<pid>.tmp``), ``*.tmp*`` anywhere in the name (older
    versions wrote ``<name>.tmp.npz``) or ``*.part``. Readers of folders and
    globs of snapshots skip these."""
    name = pathlib.Path(path).name
    return name.startswith(".") or ".tmp" in name or name.endswith(".part")


def atomic_savez(final, **arrays) -> pathlib.Path:
    """``np.savez`` of ``arrays`` to ``final`` (taken as given: no ``.npz`` is
    appended), through a temporary file renamed over it when complete.

    On any failure the temporary file is removed, ``final`` keeps its old
    content and the error names ``final``.
    """
    final = pathlib.Path(final)
    tmp = temporary_name(final)
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, final)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError) and not isinstance(exc, (BlockingIOError, InterruptedError)):
            raise type(exc)(exc.errno, f"cannot write {str(final)!r}: {exc.strerror or exc}",
                            str(final)) from None
        raise
    return final


def check_writable_dir(name: str, folder) -> pathlib.Path:
    """Create ``folder`` if needed and prove it writable before a run starts
    (``ValueError`` naming ``name`` otherwise)."""
    d = pathlib.Path(folder)
    if d.exists() and not d.is_dir():
        raise ValueError(f"{name}: {str(d)!r} exists and is not a folder")
    try:
        d.mkdir(parents=True, exist_ok=True)
        probe = d / f".dem_write_test_{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise ValueError(f"{name}: folder {str(d)!r} is not writable ({exc.strerror or exc})") \
            from None
    return d


def check_file_target(name: str, path) -> pathlib.Path:
    """A file path a run will (re)write: not a folder, in a writable folder."""
    p = pathlib.Path(path)
    if p.is_dir():
        raise ValueError(f"{name}: {str(p)!r} is a folder; give a file name (e.g. bed.ckpt.npz)")
    check_writable_dir(name, p.parent)
    return p
