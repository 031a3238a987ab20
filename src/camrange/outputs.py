"""Output paths checked before any work: a folder that is a file, a file that is a folder, an input, no write.

Every command that writes checks its outputs first, so that a mistyped path
is one line before the computation rather than a traceback, or a destroyed
input, after it. The CLI and the library (the Darknet converter) share these.

``-`` names standard output, as in other Unix tools, where a command can write
its file there (a camera file: :func:`is_stdout`); every other output refuses
it, and a path that is standard output by another name (``/dev/stdout``, the
file ``>`` sent it to), in one line, before any work.

Outputs written late say what the system refused naming the file
(:func:`writing`, :func:`write_image`): a full disk, ``out/results.jsonl: No
space left on device``. A picture or a document written whole at once
(:func:`write_file`) goes to a temporary name beside it, renamed over it once
complete: killed or refused, it is whole or absent, never cut.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from camrange.errors import CamrangeError
from camrange.paths import exists, is_folder, look

if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "check_out_file",
    "check_out_folder",
    "check_outputs_spare_inputs",
    "is_dash",
    "is_stdout",
    "same_file",
    "working_folder_removed",
    "write_file",
    "write_image",
    "writing",
]

#: Errors of writing a file that Python raises naming no file (``write``, ``flush``, ``close``).
WRITE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO})


@contextlib.contextmanager
def writing(path: Path | None) -> Iterator[None]:
    """An ``OSError`` of writing (:data:`WRITE_ERRNOS`) in the block that names no file, naming *path*.

    Opening a file names it, but writing and flushing an open one do not: a
    full disk said only ``No space left on device``. The CLI says the error
    raised again as ``camrange: error: out/results.jsonl: No space left on
    device``. Without *path* (nothing to name) the block's errors go as they are.
    """
    try:
        yield
    except OSError as exc:
        if path is None or exc.filename is not None or exc.errno not in WRITE_ERRNOS:
            raise
        raise OSError(exc.errno, exc.strerror, str(path)) from exc


def write_image(path: Path, image: np.ndarray) -> None:
    """Write *image* (BGR ``uint8``) to *path* in the format of its suffix, raising ``OSError`` naming it.

    ``cv2.imwrite`` says only ``False`` when the disk is full (and libpng
    ``Write Error`` on stderr): the image is encoded in memory and written
    by Python, so the system's reason is said with the file's name.
    """
    import cv2  # not at import: the path checks are needed where no image is written

    ok, data = cv2.imencode(path.suffix, image)
    if not ok:  # pragma: no cover - a suffix OpenCV cannot encode: the callers name .png
        raise ValueError(f"cannot encode an image as {path.suffix!r}")
    write_file(path, data.tobytes())


def write_file(path: Path, data: bytes) -> None:
    """Write *data* to *path* whole or not at all: to a temporary name beside it, then renamed over it.

    The temporary file (``.NAME.RANDOM.tmp``, hidden, in *path*'s folder: a
    rename within one file system is atomic) is removed when the write fails
    or is interrupted (``KeyboardInterrupt`` too), and an existing *path* is
    kept as it was. Only a process killed outright (``SIGKILL``) between the
    two steps leaves it behind, and *path* is still whole or absent. A link
    is written through, its target replaced; a target that is no regular
    file (``/dev/null``, a named pipe) is written in place, as there is no
    file to replace, and so is a file with other names (hard links), which
    would keep the old content. A replaced file keeps its mode; one that may
    not be written is refused (``Permission denied``), as writing it in place
    would be, not replaced through the folder. Not synced to the disk: whole
    against a killed process, not against a power cut.

    Raises
    ------
    OSError
        Naming *path*, never the temporary name: ``out/a.png: No space left on
        device`` (:data:`WRITE_ERRNOS`), ``out/a.png: Permission denied``.
    """
    target = Path(os.path.realpath(path)) if os.path.islink(path) else path
    try:
        before: os.stat_result | None = os.stat(target)
    except OSError:  # absent (or not to be looked at: the open below says why)
        before = None
    # written in place: no regular file to replace (/dev/null), or one whose other names
    # (hard links) would keep the old content
    in_place = before is not None and (not stat.S_ISREG(before.st_mode) or before.st_nlink > 1)
    if before is not None and not in_place and not os.access(target, os.W_OK):
        # a file we may not write stays as it is, as writing it in place would leave it (a
        # rename in a writable folder would replace it, and take our owner and mode)
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
    if in_place:
        with writing(path):
            path.write_bytes(data)
        return
    temp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
    try:
        with writing(path):
            # O_EXCL: never another file of that name; 0o666 less the umask, as open() gives
            fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            if before is not None:  # the replaced file's mode kept (a private 0600 stays so)
                os.chmod(temp, stat.S_IMODE(before.st_mode))  # not fchmod: POSIX only
            os.replace(temp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        if isinstance(exc, OSError) and str(temp) in (exc.filename, exc.filename2):
            raise OSError(exc.errno, exc.strerror, str(path)) from exc  # the temporary name means nothing
        raise


def is_dash(path: Path) -> bool:
    """Whether *path* is ``-``, standard output's name (``./-`` too: a path reads it so).

    Examples
    --------
    >>> is_dash(Path("-")), is_dash(Path("./-")), is_dash(Path("a/-"))
    (True, True, False)
    """
    return str(path) == "-"


def is_stdout(path: Path) -> bool:
    """Whether writing *path* writes the process's standard output: ``-``, or stdout's file by another name.

    Another name is ``/dev/stdout``, ``/proc/self/fd/1``, a terminal's
    ``/dev/pts/N``, or the file that ``>`` sent stdout to: whatever is the
    same file (device and inode) as what ``sys.stdout`` writes. A command
    that writes its file there says what it wrote on stderr, never after the
    data on stdout. Not the null device (``-o /dev/null > /dev/null`` stays
    quiet: nothing reads it), nor anything when ``sys.stdout`` has no file (a
    test's capture).
    """
    if is_dash(path):
        return True
    try:
        here, there = os.stat(path), os.fstat(sys.stdout.fileno())
        if _same(there, os.stat(os.devnull)):
            return False
    except (OSError, ValueError, AttributeError):  # no such file; no fd (io.UnsupportedOperation); None
        return False
    return _same(here, there)


def _same(a: os.stat_result, b: os.stat_result) -> bool:
    """Whether two files' stats are of one file (device and inode)."""
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def check_out_file(
    option: str, path: Path, what: str, example: str, *, replaced: bool = False, stdout: bool = False
) -> None:
    """Refuse an output file that is an existing folder, lies under an existing file, or may not be written.

    Parameters
    ----------
    option : str
        The option (or argument name) that gave *path*, for the message.
    path : Path
        The file to write; it need not exist yet.
    what : str
        What is written (``"camera file"``), for the message.
    example : str
        A file name to suggest inside a folder given by mistake (``"camera.json"``).
    replaced : bool
        The writer writes a new file and renames it over *path* (the Darknet
        converter): the folder must be writable, not an existing file, and an
        existing *path* must be a regular file (a device, FIFO or socket would
        be replaced by the new file, not written).
    stdout : bool
        The writer can write standard output (a camera file): ``-`` is taken
        as it, unchecked. Otherwise standard output is refused, as ``-`` or
        by another name (:func:`is_stdout`): a picture or a model is no text,
        and a command's own lines on stdout would go into it.

    Raises
    ------
    CamrangeError
        ``-o -: the picture cannot go to standard output; give a file name (e.g.
        picture.png)``, ``--picture /dev/stdout: is standard output; give a file
        name (e.g. picture.png)``,
        ``--out DIR: is a folder; give the camera file to write (e.g. DIR/camera.json)``,
        ``--out F/x.json: F exists and is not a folder``, or where the system
        would refuse it (:func:`_check_writable`): ``--out ro.json: cannot
        write the camera file: Permission denied``, ``--out ro/x.json: cannot
        write the camera file in ro: Permission denied``.
    """
    if is_dash(path):
        if stdout:
            return
        raise CamrangeError(
            f"{option} -: the {what} cannot go to standard output; give a file name (e.g. {example})"
        )
    if not stdout and is_stdout(path):
        raise CamrangeError(f"{option} {path}: is standard output; give a file name (e.g. {example})")
    if is_folder(path):
        raise CamrangeError(f"{option} {path}: is a folder; give the {what} to write (e.g. {path / example})")
    mode = look(path, follow_links=False)[0] if replaced else None
    if mode is not None and not stat.S_ISREG(mode) and not stat.S_ISLNK(mode):  # a device, FIFO or socket
        # renamed over, it would be replaced by a regular file (as root: /dev/null gone); a link
        # is replaced itself, and what it points to is left as it is
        raise CamrangeError(
            f"{option} {path}: is a {_kind(mode)}, which the {what} would replace; "
            f"give a file name (e.g. {example})"
        )
    folder = next((p for p in path.parents if exists(p)), None)
    if folder is not None and not is_folder(folder):
        raise CamrangeError(f"{option} {path}: {folder} exists and is not a folder")
    _check_writable(option, path, f"write the {what}", replaced=replaced)


def _kind(mode: int) -> str:
    """What a file that is no regular file nor a folder is, in words (``st_mode``)."""
    if stat.S_ISCHR(mode):
        return "character device"
    if stat.S_ISBLK(mode):
        return "block device"
    if stat.S_ISFIFO(mode):
        return "named pipe (FIFO)"
    if stat.S_ISSOCK(mode):
        return "socket"
    return "special file"


def check_out_folder(flag: str, path: Path) -> None:
    """Refuse an output folder that is an existing file (or lies under one), or unwritable, before any work.

    Parameters
    ----------
    flag : str
        The option that named it (``--out``, ``--report``), for the message.
    path : Path
        The folder; it need not exist yet.

    Raises
    ------
    CamrangeError
        ``--out -: an output folder cannot be standard output; give a folder
        name``, ``--out x: exists and is not a folder``, ``--out a/b: a exists and is
        not a folder``, or where the system would refuse it
        (:func:`_check_writable`): ``--out ro: cannot write in the folder:
        Permission denied``, ``--out ro/out: cannot create the folder in ro:
        Permission denied``.
    """
    if is_dash(path):
        raise CamrangeError(f"{flag} -: an output folder cannot be standard output; give a folder name")
    for p in (path, *path.parents):
        if exists(p):
            if not is_folder(p):
                what = "" if p == path else f" {p}"
                raise CamrangeError(f"{flag} {path}:{what} exists and is not a folder")
            break
    _check_writable(flag, path, "create the folder", folder=True)


def _check_writable(
    option: str, path: Path, doing: str, *, folder: bool = False, replaced: bool = False
) -> None:
    """Refuse an output the system would not let the user write, before any work.

    An existing output must be writable (a folder: written in and searched,
    mode ``-wx`` at least; neither needs read permission); a new one needs
    that of the nearest existing folder on its way, where it (or its first
    missing folder) is created. Checked with :func:`os.access`, as the
    system grants it: root passes everywhere but on a read-only file system.

    Parameters
    ----------
    option : str
        The option that named *path*, for the message.
    path : Path
        The output file (or, with *folder*, folder); it need not exist.
    doing : str
        What is done to a new *path* (``"write the camera file"``), for the message.
    folder : bool
        *path* is a folder.
    replaced : bool
        A file *path* is replaced (see :func:`check_out_file`): its folder is checked.

    Raises
    ------
    CamrangeError
        ``--out F: cannot write the camera file: Permission denied`` (an
        existing file), ``--out D: cannot write in the folder: Permission
        denied`` (an existing folder), ``--out D/x: cannot DOING in D:
        Permission denied``, ``--out D/a/x: cannot create folder D/a:
        Permission denied``, or ``--out D/a/x: cannot write in D: Permission
        denied`` (D may not be searched: nothing in it can be seen);
        ``Read-only file system`` on one; ``--out x.json: the working folder has
        been removed; cd to a folder that exists, or give a full path`` for a
        relative *path* there.
    """
    if not path.is_absolute() and working_folder_removed():
        # os.stat(".") still succeeds in a removed folder, and writing said `cam.json: No such
        # file or directory`, naming no option and no reason
        raise CamrangeError(
            f"{option} {path}: the working folder has been removed; cd to a folder that exists, "
            "or give a full path"
        )
    if os.path.islink(path) and not exists(path):  # a dangling link: its target is what gets written
        target = Path(os.path.realpath(path))
        if target != path:
            _walk_writable(option, path, doing, folder=folder, replaced=replaced, target=target)
            return
    _walk_writable(option, path, doing, folder=folder, replaced=replaced, target=path)


def working_folder_removed() -> bool:
    """Whether the process's working folder has been removed (``rmdir`` of it from elsewhere)."""
    try:
        os.getcwd()
    except FileNotFoundError:
        return True
    return False


def _walk_writable(
    option: str, path: Path, doing: str, *, folder: bool, replaced: bool, target: Path
) -> None:
    """:func:`_check_writable`'s walk from *target* (*path*, or the target of a dangling link)."""
    said, path = path, target
    existing = next((p for p in (path, *path.parents) if exists(p) and not (replaced and p == path)), None)
    if existing is None:  # nothing on the way can be looked at (a removed cwd): the writer says it
        return
    if existing == path:
        if folder and not os.access(path, os.W_OK | os.X_OK):
            raise CamrangeError(f"{option} {said}: cannot write in the folder: {_refusal(path)}")
        if not folder and not os.access(path, os.W_OK):
            raise CamrangeError(f"{option} {said}: cannot {doing}: {_refusal(path)}")
        return
    if os.access(existing, os.W_OK | os.X_OK):
        return
    first = next(p for p in (path, *path.parents) if p.parent == existing)
    if not os.access(existing, os.X_OK):  # nothing in it can be looked at, whether or not it exists
        done = f"write in {existing}"
    else:
        done = f"{doing} in {existing}" if first == path else f"create folder {first}"
    raise CamrangeError(f"{option} {said}: cannot {done}: {_refusal(existing)}")


def _refusal(path: Path) -> str:
    """The system's reason for a refused write at *path*: a read-only file system, else no permission."""
    try:
        read_only = bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # no statvfs (Windows)
        read_only = False
    return os.strerror(errno.EROFS if read_only else errno.EACCES)


def check_outputs_spare_inputs(outputs: Mapping[str, Path | None], inputs: Sequence[Path | None]) -> None:
    """Refuse an output that would overwrite an input, or two outputs that are one file.

    Parameters
    ----------
    outputs : mapping of str to Path or None
        Each output's option (``-o``, ``--picture``) and its path; None when not asked,
        and not checked when ``-`` (standard output, no file: :func:`check_out_file`).
    inputs : sequence of Path or None
        The files the command reads.

    Raises
    ------
    CamrangeError
        ``--picture p.png: is the input p.png; writing there would destroy it``, or
        ``--valid-out o.png: is also -o``.
    """
    seen: dict[Path, str] = {}
    sources = [p for p in inputs if p is not None]
    for option, path in outputs.items():
        if path is None or is_dash(path):
            continue
        for source in sources:
            if same_file(path, source):
                raise CamrangeError(f"{option} {path}: is the input {source}; writing there would destroy it")
        key = path.resolve()
        if key in seen:
            raise CamrangeError(f"{option} {path}: is also {seen[key]}; give each output its own file")
        seen[key] = option


def same_file(a: Path, b: Path) -> bool:
    """Whether *a* and *b* name one file (the same path, or links to one that exists)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False
