"""One results folder on disk: who wrote what in it, one writer at a
time, and writes that leave the old content or the new, never a mix.

Every command that writes into a results folder ``OUT`` goes through here:

* the ownership marker (:data:`MARKER`, :func:`claim`, :func:`disown`,
  :func:`owned`): the tool lists every path it writes, so that a later run
  replaces or deletes exactly those and nothing a user put there;
* the guards: :func:`check_out` refuses a file, or a folder holding
  anything the tool cannot prove it wrote (:func:`foreign`), before hours of
  work; :func:`refuse_foreign` refuses named files that exist and are not
  the tool's (:func:`not_ours`);
* the lock (:func:`writing`): one writing process per folder;
* atomic writes: :func:`bevel_taichi.files.write_atomic` for one file,
  :func:`replace_together` for entries (zarr stores, JSON files) that must
  change together, with rollback; :func:`sweep` cleans up after an
  interrupted one.

No Taichi and no numbers: what the entries hold is the caller's business
(:mod:`bevel_taichi.store`, the continuation, the basins, the point).
"""

from __future__ import annotations

import fnmatch
import json
import os
import shutil
import socket
import tempfile
import threading
import time
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

from ._version import __version__
from .errors import FolderBusy, InputError, RunError
from .files import write_atomic

__all__ = ["LOCK", "MARKER", "TEMP_PATTERNS", "check_out", "check_writable", "claim", "disown", "foreign",
           "is_temporary", "marked", "not_ours", "owned", "refuse_foreign", "replace_together", "sweep",
           "writing"]

#: The ownership marker: the paths the tool wrote, by writer, and the spec hash.
MARKER = ".bevel-taichi.json"
#: The lock file of a folder being written (:func:`writing`).
LOCK = ".bevel-taichi.lock"
#: Temporary names of the tool's writes: removed (or restored) by :func:`sweep`.
TEMP_PATTERNS = (".results-*", ".old-*", ".figures-*", ".*.tmp")


# --- the folder and its guard ---------------------------------------------------

def check_writable(out: Path) -> None:
    """Create ``out`` if needed; RunError when it cannot be created or written."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunError(f"cannot create output directory {out}: {exc.strerror or exc}") from exc
    if not os.access(out, os.W_OK):
        raise RunError(f"output directory {out} is not writable")


# --- ownership of a results directory -------------------------------------------

def _marker(out: Path) -> dict | None:
    try:
        data = json.loads((out / MARKER).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("paths"), list) else None


def _update_marker(out: str | os.PathLike, paths, spec_hash=None, *, drop=(), by: str | None = None) -> None:
    """Add ``paths`` to (and remove ``drop`` from) the marker of ``out``,
    atomically; set its spec hash when one is given; ``by`` also files
    ``paths`` under that writer's name."""
    out = Path(out)
    marker = _marker(out) or {"tool": "bevel-taichi", "spec_hash": None, "paths": []}
    added, dropped = {str(p) for p in paths}, {str(p) for p in drop}
    marker["paths"] = sorted((set(marker["paths"]) | added) - dropped)
    writers = {name: set(files) - dropped for name, files in marker.get("writers", {}).items()}
    if by is not None:
        writers[by] = writers.get(by, set()) | added
    marker["writers"] = {name: sorted(files) for name, files in sorted(writers.items()) if files}
    if spec_hash is not None:
        marker["spec_hash"] = spec_hash
    marker["version"] = __version__
    write_atomic(out / MARKER, json.dumps(marker, indent=1) + "\n")


def claim(out: str | os.PathLike, *relative_paths: str, spec_hash: str | None = None,
          by: str | None = None) -> None:
    """Record that the tool wrote ``relative_paths`` (relative to ``out``)
    into ``out``: every writer calls this after writing a file there, so a
    later run may replace or delete exactly those. Creates the marker (spec
    hash null) when ``out`` has none yet; ``spec_hash`` sets the hash of the
    results the directory holds; ``by`` names the writer ("report",
    "point", ...), so that it can tell its own files from another writer's
    (the report removes only the figures the report wrote)."""
    _update_marker(out, relative_paths, spec_hash, by=by)


def disown(out: str | os.PathLike, *relative_paths: str) -> None:
    """Remove ``relative_paths`` from the marker (the tool deleted them)."""
    if _marker(Path(out)) is not None:
        _update_marker(out, (), drop=relative_paths)


def owned(out: str | os.PathLike, by: str | None = None) -> set[str]:
    """The paths the marker of ``out`` lists (empty set without a marker);
    with ``by``, only those claimed by that writer."""
    marker = _marker(Path(out))
    if not marker:
        return set()
    return set(marker["paths"]) if by is None else set(marker.get("writers", {}).get(by, ()))


def marked(out: str | os.PathLike) -> bool:
    """Whether ``out`` carries the marker of a bevel-taichi results directory."""
    return _marker(Path(out)) is not None


def is_temporary(name: str) -> bool:
    """Whether ``name`` is one of the tool's temporary names."""
    return any(fnmatch.fnmatchcase(name, pattern) for pattern in TEMP_PATTERNS)


def check_out(out: Path) -> None:
    """Refuse an output path that is a file, or a directory holding anything
    the tool cannot prove it wrote; touch nothing."""
    if out.exists() and not out.is_dir():
        raise InputError(f"output directory {out} is an existing file; give -o a directory")
    theirs = foreign(out)
    if theirs:
        shown = ", ".join(theirs[:5]) + (f" and {len(theirs) - 5} more" if len(theirs) > 5 else "")
        raise InputError(f"{out} holds files bevel-taichi did not write ({shown}); refusing to "
                         f"touch them: choose another -o (or move them away)")


def foreign(out: str | os.PathLike) -> list[str]:
    """Paths in ``out`` (relative, sorted) the tool cannot prove it wrote:
    neither listed in the marker, nor the marker or the lock file, nor a
    temporary name, nor a directory holding only such paths."""
    out = Path(out)
    mine = owned(out)

    def walk(folder: Path, prefix: str) -> tuple[list[str], bool]:
        """(foreign paths under folder, whether folder holds anything owned)."""
        found, any_owned = [], False
        for entry in sorted(os.listdir(folder)):
            rel, path = prefix + entry, folder / entry
            if rel in mine or rel in (MARKER, LOCK) or is_temporary(entry):
                any_owned = any_owned or rel in mine
                continue
            if not path.is_dir() or path.is_symlink():
                found.append(rel)
                continue
            inner, inner_owned = walk(path, rel + "/")
            found += inner if inner_owned or not inner else [rel]
            any_owned = any_owned or inner_owned
        return found, any_owned

    return walk(out, "")[0] if out.is_dir() else []


def not_ours(out: Path, rels: Iterable[str]) -> list[str]:
    """Those of ``rels`` that exist in ``out`` but its marker does not list."""
    mine = owned(out)
    return [rel for rel in rels if (out / rel).exists() and rel not in mine]


def refuse_foreign(out: Path, rels: Iterable[str]) -> None:
    """InputError when one of ``rels`` (files about to be written into
    ``out``) would replace a file this tool did not write."""
    foreign_ = not_ours(out, rels)
    if foreign_:
        raise InputError(f"{out}: {', '.join(foreign_)} already exist{'s' if len(foreign_) == 1 else ''} "
                         "and bevel-taichi did not write them; move them away or choose another -o OUT")


def replace_together(out: Path, entries: dict[str, Callable[[Path], None]], *, by: str | None = None) -> None:
    """Write the top-level ``entries`` of ``out`` (name -> a function that
    writes that file or folder at the path it is given) so that ``out``
    holds either all the old ones or all the new ones.

    Each entry is built under a temporary folder in ``out``, the names are
    claimed (``by`` the named writer), then the old entries are moved aside
    into an ``.old-*`` folder and the new ones renamed into place. When a
    writer or a rename fails (or the process is interrupted), the new
    entries placed so far are removed, the old ones are put back, and the
    exception propagates; ``out`` then holds exactly what it held before.
    A process killed midway leaves temporary names, which :func:`sweep`
    removes or, for an ``.old-*`` entry whose target is missing, restores.
    """
    check_writable(out)
    tmp = Path(tempfile.mkdtemp(prefix=".results-", dir=out))
    old = out / (".old-" + tmp.name.removeprefix(".results-"))
    moved, placed = [], []
    try:
        for name, write in entries.items():
            write(tmp / name)
        claim(out, *entries, by=by)   # before the renames: never an unlisted result in out
        old.mkdir()
        for name in entries:
            if os.path.lexists(out / name):
                os.replace(out / name, old / name)
                moved.append(name)
        for name in entries:
            os.replace(tmp / name, out / name)
            placed.append(name)
    except BaseException:
        for name in placed:
            _remove(out / name)
        for name in moved:
            os.replace(old / name, out / name)
        raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)


def _remove(path: Path) -> None:
    shutil.rmtree(path) if path.is_dir() and not path.is_symlink() else path.unlink(missing_ok=True)


def sweep(out: str | os.PathLike) -> list[str]:
    """Remove leftovers of the tool's temporary names in ``out`` and
    ``out/figures`` (an interrupted write); return what was removed. The
    entries of an ``.old-*`` folder (a :func:`replace_together` cut short)
    are put back where their targets are missing."""
    out, removed = Path(out), []
    for folder in (out, out / "figures"):
        if not folder.is_dir():
            continue
        for entry in sorted(os.listdir(folder)):
            if not is_temporary(entry):
                continue
            path = folder / entry
            if folder == out and entry.startswith(".old-") and path.is_dir():
                for name in sorted(os.listdir(path)):
                    if not os.path.lexists(out / name):
                        os.replace(path / name, out / name)
            _remove(path)
            removed.append(str(path.relative_to(out)))
    return removed


# --- one writer per results directory ---------------------------------------------

try:
    import fcntl
except ImportError:        # Windows: no flock; the folder is written unlocked
    fcntl = None

#: Locks this process holds, by the directory's real path: [fd, depth, dirs
#: created to hold the lock]. A command that calls another (run renders the
#: report, check runs the study) takes the same lock again, and flock would
#: refuse a second descriptor of one process.
_HELD: dict[str, list] = {}
_HELD_GUARD = threading.Lock()


@contextmanager
def writing(out: str | os.PathLike | None):
    """Hold the lock of results directory ``out`` while the block writes it.

    The lock is an OS file lock (``flock``) on ``out/LOCK``, so it goes
    with its holder: a killed process leaves no stale lock, only a file the
    next writer locks again. Taking it does not wait: while another process
    holds it, :class:`~bevel_taichi.errors.FolderBusy` (exit 2) names the
    folder and the holder's pid and start time, and nothing in ``out`` is
    touched. The same process may take it again inside the block. ``out``
    is created if needed; on release the lock file is removed, and so are
    the directories made for it that are still empty. Without ``fcntl``
    (Windows), where ``out`` cannot be created or the lock file cannot be
    opened (the command's own checks report that), or on a file system
    without locks, the block runs unlocked. ``out`` None: no lock."""
    if out is None or fcntl is None:
        yield
        return
    key = os.path.realpath(out)
    with _HELD_GUARD:
        held = _HELD.get(key)
        if held is not None:
            held[1] += 1
    if held is None:
        held = _acquire(Path(out))
        if held is not None:
            with _HELD_GUARD:
                _HELD[key] = held
    try:
        yield
    finally:
        if held is not None:
            with _HELD_GUARD:
                held[1] -= 1
                last = held[1] == 0
                if last:
                    del _HELD[key]
            if last:
                _release(Path(out), held)


def _acquire(out: Path) -> list | None:
    """Lock ``out`` (see :func:`writing`): [fd, 1, created dirs], or None
    where the folder is written unlocked. FolderBusy while another holds it."""
    if out.exists() and not out.is_dir():
        return None
    created = [p for p in (out, *out.parents) if not p.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    path = out / LOCK
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError:
            _remove_empty(created)
            return None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise FolderBusy(f"{out} is being written by another bevel-taichi process ({holder}); "
                             f"wait until it has finished, or use another results folder") from None
        except OSError:                     # a file system without locks
            os.close(fd)
            _remove_empty(created)
            return None
        try:                                # the holder before us may have removed the file meanwhile
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    started = datetime.now().astimezone().isoformat(timespec="seconds")
    record = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started": started}) + "\n"
    os.ftruncate(fd, 0)
    os.pwrite(fd, record.encode(), 0)
    return [fd, 1, created]


def _holder(fd: int) -> str:
    """Who holds the lock of ``fd``'s file, from its record: the holder
    writes it just after locking, so an empty record is read again briefly."""
    for _ in range(40):
        try:
            data = json.loads(os.pread(fd, 4096, 0) or b"null")
        except (OSError, ValueError):
            data = None
        if isinstance(data, dict) and "pid" in data:
            host = f" on {data['host']}" if data.get("host") not in (None, socket.gethostname()) else ""
            return f"pid {data['pid']}{host}, started {data.get('started', 'at an unknown time')}"
        time.sleep(0.025)
    return "pid unknown"


def _release(out: Path, held: list) -> None:
    """Remove the lock file (still locked, so that a writer waiting on it
    sees it gone and locks a new one), unlock, and remove the directories
    created for the lock that nothing else went into."""
    fd, _, created = held
    try:
        (out / LOCK).unlink(missing_ok=True)
    except OSError:
        pass
    os.close(fd)
    _remove_empty(created)


def _remove_empty(folders: list[Path]) -> None:
    """rmdir each of ``folders`` (deepest first) while it is empty."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return
