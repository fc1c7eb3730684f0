"""Writing without leaving anything half-written: temporary names, then a rename.

:func:`atomic_path` gives a temporary path next to the target and renames it into place
only when the block finishes without error. :class:`Staging` does the same for a whole run:
everything is written into a hidden folder inside the output folder and moved into place by
:meth:`Staging.commit`; :meth:`Staging.abort` removes it.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = ["Staging", "atomic_path", "partial_path", "write_text"]


def partial_path(target: str | Path) -> Path:
    """Return a hidden temporary name next to ``target`` that keeps its suffix.

    The suffix is kept so that writers which pick a format from it (VTK, imageio) still
    work. Nothing is created: the writer creates the file with the usual permissions.
    """
    target = Path(target)
    return target.with_name(f".{target.stem}.{os.getpid()}.partial{target.suffix}")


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
        tmp.unlink(missing_ok=True)


def write_text(target: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``target`` through a temporary name."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _replace(source: Path, target: Path) -> None:
    """Move ``source`` onto ``target`` (file or folder), replacing what was there."""
    target.parent.mkdir(parents=True, exist_ok=True)
    if source.is_dir():
        old = None
        if target.exists():
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, old)
        os.replace(source, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return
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


class Staging:
    """A hidden folder inside ``out_dir`` where a run writes, moved into place at the end.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The output folder (created when missing).

    Raises
    ------
    OSError
        When the folder cannot be created or written.
    """

    def __init__(self, out_dir: str | Path) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.root = Path(tempfile.mkdtemp(prefix=".bloomfront-", dir=self.out_dir))
        self._elsewhere: dict[Path, Path] = {}

    def path(self, name: str) -> Path:
        """Return where to write ``name`` (relative to the output folder) for now."""
        path = self.root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    def elsewhere(self, target: str | Path) -> Path:
        """Return where to write a file whose final place is ``target`` (anywhere).

        Raises
        ------
        OSError
            At once, naming ``target``, when no file can be created in its folder.
        """
        target = Path(target)
        _probe(target)
        path = self.root / "_elsewhere" / f"{len(self._elsewhere)}{target.suffix}"
        path.parent.mkdir(parents=True, exist_ok=True)
        self._elsewhere[path] = target
        return path

    def commit(self) -> list[Path]:
        """Move everything written into place; return the final paths."""
        done = []
        for source, target in self._elsewhere.items():  # first: the likeliest to fail
            if source.exists():
                try:
                    _replace(source, target)
                except OSError as error:
                    raise OSError(error.errno, error.strerror, str(target)) from None
                done.append(target)
        for source in sorted(self.root.iterdir()):
            if source.name == "_elsewhere":
                continue
            target = self.out_dir / source.name
            _replace(source, target)
            done.append(target)
        shutil.rmtree(self.root, ignore_errors=True)
        return done

    def abort(self) -> None:
        """Remove everything written so far."""
        shutil.rmtree(self.root, ignore_errors=True)
