"""One writer per case, per prepared state and per campaign: an exclusive flock(2) on a lock
file beside the folder it guards, held for the whole command.

The kernel drops a flock when its holder dies (SIGKILL, a node's crash on a local disk), so a
lock is never stale; the file itself stays and says who held it last. What it relies on: the
file system must pass flock between the hosts that share it. Local disks and NFSv4 do (flock is
emulated by POSIX byte-range locks there), Lustre only when mounted with `-o flock` (not
`localflock`, which locks per node), GPFS does; on NFSv3 without lockd, or Lustre `noflock`,
flock fails (we then stop, saying so) or locks one host only (two hosts could both write).
docs/reliability.md says the same for a cluster.
"""

import contextlib
import errno
import fcntl
import os
import socket
import time

from dryconv.core.errors import CaseError


class Busy(CaseError):
    """Another command holds the lock: the message names it (exit 2 at once)."""


def holder(path):
    """ "PID p on host h since t" from a lock file's text, or "another command"."""
    try:
        with open(path) as f:
            pid, host, since = f.read().split()[:3]
        return f"PID {pid} on host {host} since {since}"
    except (OSError, ValueError):
        return "another command"


@contextlib.contextmanager
def exclusive(path, what, wait=False, waiting=None):
    """Hold an exclusive lock on `path` while the block runs. With wait=False a held lock raises
    Busy naming `what` and its holder; with wait=True it waits (after printing `waiting`)."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        raise CaseError(f"cannot create the lock file {path}: {err.strerror}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            if err.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise CaseError(
                    f"cannot lock {path} ({err.strerror}): this file system does "
                    "not support flock; see docs/reliability.md"
                ) from None
            if not wait:
                raise Busy(
                    f"{what} is being run by {holder(path)} (lock {path}); wait for it "
                    "or stop it, then run the same command again"
                ) from None
            if waiting:
                print(waiting.format(holder=holder(path)), flush=True)
            fcntl.flock(fd, fcntl.LOCK_EX)
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()} {socket.gethostname()} {stamp}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock
