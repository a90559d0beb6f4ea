"""Files a case can trust: written whole or not at all (a temporary file, fsync, rename), read
back only when their size and sha256 match what was recorded when they were made, and restarts
whose LIGGGHTS header is checked before LIGGGHTS reads them (a damaged restart makes it hang or
loop, issue #13)."""

import hashlib
import json
import os
import struct

from dryconv.core.errors import CaseError

# write_restart begins with the int flag VERSION (0), the length of the version string and the
# string itself, "Version LIGGGHTS-PUBLIC 3.8.0, ..." (LAMMPS's WriteRestart::header()).
RESTART_MAGIC = b"Version LIGGGHTS"
CHUNK = 1 << 20


def sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(CHUNK), b""):
            digest.update(block)
    return digest.hexdigest()


def fingerprint(path):
    """{"size": bytes, "sha256": hex} of a file, as a marker records it."""
    return {"size": os.path.getsize(path), "sha256": sha256(path)}


def write_text(path, text):
    """Write `path` whole or not at all: a temporary file beside it, fsync, rename. A full disk
    or any other write error raises OSError and leaves the old file (or none)."""
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise


def write_json(path, record):
    write_text(path, json.dumps(record, indent=2) + "\n")


def read_json(path, what):
    """A record we wrote; a truncated or damaged one is a CaseError naming it and `what` to do."""
    try:
        with open(path) as f:
            return json.load(f)
    except (ValueError, UnicodeDecodeError):
        raise CaseError(f"{path} is damaged (not valid JSON); {what}") from None


def check_restart_header(path):
    """None when `path` starts as a LIGGGHTS restart, else what is wrong with it."""
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as f:
            head = f.read(8 + len(RESTART_MAGIC))
    except OSError as err:
        return err.strerror.lower()
    if size == 0:
        return "it is empty (0 bytes)"
    if len(head) < 8 + len(RESTART_MAGIC):
        return f"it is {size} bytes, too short for a restart"
    flag, length = struct.unpack("<ii", head[:8])
    if flag != 0 or not 0 < length < 4096 or head[8:] != RESTART_MAGIC:
        return "its header is not that of a LIGGGHTS restart"
    return None


def verify(path, recorded, remedy):
    """Raise a CaseError naming `path` unless it exists with the recorded size and sha256 (and,
    for a restart, a restart's header). `remedy` says what to do."""
    name = os.path.basename(path)
    if not os.path.exists(path):
        raise CaseError(f"{path} is missing; {remedy}")
    if name.endswith(".restart"):
        wrong = check_restart_header(path)
        if wrong:
            raise CaseError(f"{path} is damaged: {wrong}; {remedy}")
    if recorded is None:
        return
    size = os.path.getsize(path)
    if size != recorded["size"]:
        raise CaseError(
            f"{path} is damaged: {size} bytes where {recorded['size']} were written;" f" {remedy}"
        )
    if sha256(path) != recorded["sha256"]:
        raise CaseError(
            f"{path} is damaged: its sha256 differs from the one recorded when it "
            f"was written; {remedy}"
        )


def free_bytes(path):
    """Bytes that an unprivileged writer can still use on the file system of `path`."""
    st = os.statvfs(path)
    return st.f_bavail * st.f_frsize
