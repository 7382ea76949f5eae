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
from typing import Any

import numpy as np

__all__ = ["atomic_savez", "check_writable_dir", "check_file_target", "is_temporary", "Writer"]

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


class Writer:
    """What a run's writers share (:class:`dem.Checkpoint`,
    :class:`dem.Snapshots`): an observer of ``Simulation.run(observers=[...])``
    with a trigger, HOOMD's ``write.GSD(trigger, filename)``. When the run
    begins it checks its target (:meth:`prepare`) and fixes the trigger on the
    run's sample grid; after every sample it writes when the trigger is due.

    A writer names its target in ``target`` (the attribute holding the path),
    ``target_name`` (what messages call it) and ``target_check``
    (:func:`check_file_target` or :func:`check_writable_dir`), and defines
    ``_start(sim, observers)`` (the trigger, and a write of the start if it
    makes one), ``_due(sim)`` and ``_write(sim)``.
    """

    target = "path"
    target_name = "path"
    target_check: Any = staticmethod(check_file_target)   # (name, target) -> path
    _started = False

    def prepare(self, sim) -> None:
        """Check the target (a folder is created) before the run does any work."""
        type(self).target_check(self.target_name, getattr(self, self.target))

    def begin_run(self, sim, observers) -> None:
        """Check the target, then fix the trigger for ``sim``'s sample grid."""
        self.prepare(sim)
        self._started = True
        self._start(sim, tuple(observers))

    def __call__(self, sim) -> None:
        if not self._started:
            raise RuntimeError(f"{type(self).__name__} is called by Simulation.run "
                               f"(pass it in observers=)")
        if self._due(sim):
            self._write(sim)

    def end_run(self, sim, error) -> None:
        """Nothing to finish: every file is complete when written."""

    def _start(self, sim, observers: tuple) -> None:    # pragma: no cover - writers define it
        raise NotImplementedError

    def _due(self, sim) -> bool:                        # pragma: no cover
        raise NotImplementedError

    def _write(self, sim) -> object:                    # pragma: no cover
        raise NotImplementedError
