"""Writing without leaving anything half-written: temporary names, then a rename.

:func:`atomic_path` gives a temporary path next to the target and renames it into place
only when the block finishes without error. :class:`Staging` does the same for a whole run:
everything is written into a hidden folder inside the output folder and moved into place by
:meth:`Staging.commit`; :meth:`Staging.abort` removes it.

A run only ever replaces or removes files that bloomfront wrote: the output folder keeps a
manifest, :data:`MANIFEST`, of the files the last run wrote there. A file in a path the run
would write that is not listed there (the user's own) is refused unless ``overwrite`` is
given; other files of the user, in ``frames/`` or anywhere else, are never touched.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import socket
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

from app.errors import AppError

__all__ = [
    "MANIFEST",
    "add_to_manifest",
    "Staging",
    "atomic_path",
    "partial_path",
    "remove_quietly",
    "write_text",
]

#: The output folder's list of the files bloomfront wrote there (relative, POSIX).
MANIFEST = ".bloomfront-files.json"
_PREFIX = ".bloomfront-"  # the staging folders' names
_OWNER = ".owner"  # inside a staging folder: the host and process that made it


def partial_path(target: str | Path) -> Path:
    """Return a hidden temporary name next to ``target`` that keeps its suffix.

    The suffix is kept so that writers which pick a format from it (VTK, imageio) still
    work. Nothing is created: the writer creates the file with the usual permissions.
    """
    target = Path(target)
    return target.with_name(f".{target.stem}.{os.getpid()}.partial{target.suffix}")


def remove_quietly(path: str | Path) -> None:
    """Remove the file ``path`` if it is there; never raise (cleanup after another error).

    On a read-only file system, or one that has gone away, cleanup cannot succeed, and
    raising there would hide the error that made the cleanup necessary.
    """
    with contextlib.suppress(OSError):
        Path(path).unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``target``; rename it to ``target`` on success.

    On an error the temporary file is removed and ``target`` is left as it was.

    Parameters
    ----------
    target : str or pathlib.Path
        The final file.

    Yields
    ------
    pathlib.Path
        Where to write.
    """
    target = Path(target)
    tmp = partial_path(target)
    try:
        yield tmp
        os.replace(tmp, target)
    finally:
        remove_quietly(tmp)


def write_text(target: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``target`` through a temporary name."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _move(source: Path, target: Path) -> None:
    """Move the file ``source`` onto ``target``, replacing the file that was there."""
    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        os.replace(source, target)
    except OSError:  # another file system: copy next to the target, then rename
        with atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)
        source.unlink()


def _probe(target: Path) -> None:
    """Raise OSError (naming ``target``) when ``target``'s folder cannot take a new file.

    A folder that does not exist yet is probed where it would be made; nothing is left.
    """
    folder = target.absolute().parent
    while not folder.exists():
        folder = folder.parent
    try:
        handle, name = tempfile.mkstemp(prefix=".bloomfront-probe-", dir=folder)
    except OSError as error:
        raise OSError(error.errno, error.strerror, str(target)) from None
    os.close(handle)
    os.unlink(name)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def _remove_stale(out_dir: Path) -> None:
    """Remove the staging folders of runs on this machine whose process is gone."""
    host = socket.gethostname()
    for entry in out_dir.glob(f"{_PREFIX}*"):
        if entry.is_symlink() or not entry.is_dir():
            continue
        try:
            owner = json.loads((entry / _OWNER).read_text(encoding="utf-8"))
            stale = owner["host"] == host and not _alive(int(owner["pid"]))
        except (OSError, ValueError, KeyError, TypeError):
            continue  # being made right now, or not one of ours
        if stale:
            shutil.rmtree(entry, ignore_errors=True)


def _read_manifest(out_dir: Path) -> set[str]:
    try:
        files = json.loads((out_dir / MANIFEST).read_text(encoding="utf-8"))["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return set()  # none (or unreadable): no file there counts as ours
    return {f for f in files if isinstance(f, str)} if isinstance(files, list) else set()


def _write_manifest(out_dir: Path, files: Iterable[str]) -> None:
    doc = {"written_by": "bloomfront", "files": sorted(files)}
    write_text(out_dir / MANIFEST, json.dumps(doc, indent=1) + "\n")


def add_to_manifest(out_dir: str | Path, names: Iterable[str]) -> None:
    """Record files written into a run's output folder after the run (``score.json``).

    The next run into the folder then treats them as its own: it replaces them, or removes
    them when it does not write them again, so that no result of an earlier run outlives it.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The output folder.
    names : iterable of str
        The files, relative to ``out_dir``.
    """
    out_dir = Path(out_dir)
    _write_manifest(out_dir, _read_manifest(out_dir) | set(names))


class Staging:
    """A hidden folder inside ``out_dir`` where a run writes, moved into place at the end.

    Creating one also removes the staging folders that runs on this machine left behind
    when they were killed.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The output folder (created when missing).
    overwrite : bool, optional
        Replace files in the paths the run writes even when bloomfront did not write them.

    Raises
    ------
    OSError
        When the folder cannot be created or written.
    """

    def __init__(self, out_dir: str | Path, *, overwrite: bool = False) -> None:
        self.out_dir = Path(out_dir)
        self.overwrite = overwrite
        self.created = not self.out_dir.exists()
        self.out_dir.mkdir(parents=True, exist_ok=True)
        _remove_stale(self.out_dir)
        self.owned = _read_manifest(self.out_dir)
        try:  # errors name the output folder, not the hidden one
            self.root = Path(tempfile.mkdtemp(prefix=f"{_PREFIX}{os.getpid()}-", dir=self.out_dir))
        except OSError as error:
            raise OSError(error.errno, error.strerror, str(self.out_dir)) from None
        owner = {"host": socket.gethostname(), "pid": os.getpid()}
        try:
            (self.root / _OWNER).write_text(json.dumps(owner), encoding="utf-8")
        except OSError as error:
            self.abort()
            raise OSError(error.errno, error.strerror, str(self.out_dir)) from None
        self._elsewhere: dict[Path, Path] = {}

    def path(self, name: str) -> Path:
        """Return where to write ``name`` (relative to the output folder) for now."""
        path = self.root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    def elsewhere(self, target: str | Path) -> Path:
        """Return where to write a file whose final place is ``target`` (anywhere).

        A ``target`` inside the output folder is written like the run's other files (and
        listed in the manifest); one outside it replaces what was there.

        Raises
        ------
        OSError
            At once, naming ``target``, when no file can be created in its folder.
        """
        target = Path(target)
        inside = self._relative(target)
        if inside is not None:
            self.claim([inside])
            return self.path(inside)
        _probe(target)
        path = self.root / "_elsewhere" / f"{len(self._elsewhere)}{target.suffix}"
        path.parent.mkdir(parents=True, exist_ok=True)
        self._elsewhere[path] = target
        return path

    def _relative(self, target: Path) -> str | None:
        """``target`` relative to the output folder (POSIX), or None when outside it."""
        folder, full = self.out_dir.resolve(), target.resolve()
        if full == folder or not full.is_relative_to(folder):
            return None
        return full.relative_to(folder).as_posix()

    def final(self, path: str | Path) -> Path:
        """Return the final place of ``path``, a file in the staging folder (else ``path``).

        Messages name the file the user asked for, never the hidden staging folder.
        """
        path = Path(path)
        if not path.is_relative_to(self.root):
            return path
        partial = re.fullmatch(r"\.(.+)\.\d+\.partial(\.[^.]*)?", path.name)
        if partial:  # a temporary name of atomic_path
            path = path.with_name(partial.group(1) + (partial.group(2) or ""))
        if path in self._elsewhere:
            return self._elsewhere[path]
        return self.out_dir / path.relative_to(self.root)

    def claim(self, names: Iterable[str]) -> None:
        """Check that the files ``names`` (relative to the output folder) may be written.

        Raises
        ------
        AppError
            When one of them is there and bloomfront did not write it (and ``overwrite``
            is not given), or a folder of the run's is a file there.
        """
        names = list(names)
        for name in names:
            for parent in list(Path(name).parents)[:-1]:
                if (self.out_dir / parent).is_file():
                    raise AppError(
                        f"{self.out_dir / parent} is a file where bloomfront writes a folder; "
                        "move it away or choose another output folder"
                    )
        if self.overwrite:
            return
        theirs = [n for n in names if n not in self.owned and os.path.lexists(self.out_dir / n)]
        if theirs:
            more = f" (and {len(theirs) - 1} more)" if len(theirs) > 1 else ""
            raise AppError(
                f"{self.out_dir}: holds {theirs[0]}{more}, which bloomfront did not write; "
                "move it away, choose another output folder, or pass --overwrite to replace "
                "such files"
            )

    def _written(self) -> list[str]:
        """Return the files written so far, relative to the output folder (POSIX)."""
        names = []
        for path in self.root.rglob("*"):
            rel = path.relative_to(self.root)
            if rel.parts[0] in ("_elsewhere", _OWNER) or path.is_dir():
                continue
            names.append(rel.as_posix())
        return sorted(names)

    def commit(self) -> list[Path]:
        """Move everything written into place; return the final paths.

        Files of the earlier run (those in the manifest) that this run did not write are
        removed; no other file is replaced or removed.

        Returns
        -------
        list of pathlib.Path
            The top-level files and folders of the output folder that were written, then
            the files written elsewhere.
        """
        names = self._written()
        self.owned = _read_manifest(self.out_dir)  # a run that finished meanwhile owns more
        self.claim(names)
        done = []
        for source, target in self._elsewhere.items():  # first: the likeliest to fail
            if source.exists():
                try:
                    _move(source, target)
                except OSError as error:
                    raise OSError(error.errno, error.strerror, str(target)) from None
                done.append(target)
        # listed before the files move in, so a run killed halfway still owns them all
        _write_manifest(self.out_dir, self.owned | set(names))
        for name in names:
            _move(self.root / name, self.out_dir / name)
        for name in sorted(self.owned - set(names)):  # the earlier run's, not rewritten
            remove_quietly(self.out_dir / name)
            for parent in list(Path(name).parents)[:-1]:
                with contextlib.suppress(OSError):  # only when left empty
                    (self.out_dir / parent).rmdir()
        _write_manifest(self.out_dir, names)
        self.owned = set(names)
        shutil.rmtree(self.root, ignore_errors=True)
        top = sorted({self.out_dir / Path(name).parts[0] for name in names})
        return top + done

    def abort(self) -> None:
        """Remove everything written so far (never raises)."""
        shutil.rmtree(self.root, ignore_errors=True)

    @contextlib.contextmanager
    def aborting(self) -> Iterator[Staging]:
        """Abort on any error in the block, leaving the output folder as it was.

        The folder is removed again when it was made for this run (and is empty), and an
        OSError is raised again naming its file's final path, never the hidden one.
        """
        try:
            yield self
        except BaseException as error:
            self.abort()
            if self.created:
                with contextlib.suppress(OSError):
                    self.out_dir.rmdir()
            if isinstance(error, OSError) and error.filename is not None:
                final = str(self.final(error.filename))
                raise OSError(error.errno, error.strerror, final) from None
            raise
