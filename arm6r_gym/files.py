"""Files that are never lost or left half-written: atomic writes, outputs checked before the
work, and the one rule for ``--force`` (it removes only a run folder this program made).

Every output goes through :func:`atomic_path`: the data is written to a temporary name in
the same folder, flushed to disk, then renamed over the target in one step (``os.replace``),
so a crash, a kill or a full disk leaves either the old file or the new one, never a
truncated one.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = ["RUN_MARKERS", "RUN_ENTRIES", "atomic_path", "atomic_write_text", "check_output",
           "remove_run_folder"]

#: A folder is a run folder made by ``arm6r train`` when it holds both of these.
RUN_MARKERS = ("args.yml", "command.txt")
#: Everything ``arm6r train`` writes into a run folder (names and glob patterns).
RUN_ENTRIES = ("config.yml", "args.yml", "resumes.yml", "command.txt", "progress.csv", "summary.json",
               "model.zip", "best_model.zip", "eval", "checkpoints", "tb", ".*.tmp*", "*.tmp")


@contextlib.contextmanager
def atomic_path(path: str | Path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` atomically,
    on any error it is removed and ``path`` is untouched.

    ``suffix`` is the temporary name's ending (writers such as ``np.savez`` or SB3's
    ``save`` add their own extension when it is missing)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + suffix, dir=path.parent or ".")
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        # mkstemp makes the file 0600: give it the mode an ordinary write would have
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def check_output(path: str | Path, force: bool = False, suffixes: tuple[str, ...] = ()) -> Path:
    """Check before any work that ``path`` can be written: the right ending, no existing file
    unless ``force``, and a folder that exists (or can be made) and accepts a new file.

    Raises ValueError, FileExistsError or OSError with one line naming the path."""
    p = Path(path)
    if suffixes and p.suffix.lower() not in suffixes:
        raise ValueError(f"{path}: the output must end in {' or '.join(suffixes)}")
    if p.is_dir():
        raise IsADirectoryError(f"{path}: is a folder, not a file")
    if p.exists() and not force:
        raise FileExistsError(f"{path} exists; pass --force to overwrite it")
    folder = p.parent if str(p.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".probe", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise OSError(f"{path}: cannot write there ({err.strerror or err})") from None
    return p


def _is_protected(folder: Path) -> str | None:
    """Why ``folder`` may never be removed, or None."""
    resolved = folder.resolve()
    cwd = Path.cwd().resolve()
    if resolved == Path(resolved.anchor):
        return "it is the file system root"
    if resolved == Path.home().resolve():
        return "it is the home folder"
    if resolved == cwd or resolved in cwd.parents:
        return "it is the current folder or one of its parents"
    return None


def _is_run_entry(entry: Path) -> bool:
    return any(entry.match(pattern) for pattern in RUN_ENTRIES)


def remove_run_folder(folder: str | Path) -> None:
    """Remove a run folder that ``arm6r train`` made, and nothing else.

    Refuses (ValueError, one line saying why) the file system root, the home folder, the
    current folder or a parent of it, a folder without the run markers
    (:data:`RUN_MARKERS`) and a folder holding anything a run does not write
    (:data:`RUN_ENTRIES`); symbolic links are removed as links, never followed."""
    import shutil

    folder = Path(folder)
    why = _is_protected(folder)
    if why is None and folder.is_symlink():
        why = "it is a symbolic link"
    if why is None and not all((folder / m).is_file() for m in RUN_MARKERS):
        why = f"it is not a run folder made by arm6r train (no {' and '.join(RUN_MARKERS)})"
    if why is None:
        foreign = sorted(e.name for e in folder.iterdir() if not _is_run_entry(e))
        if foreign:
            shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            why = f"it holds files a run does not write ({shown})"
    if why is not None:
        raise ValueError(f"--force will not remove {folder}: {why}")
    shutil.rmtree(folder)
