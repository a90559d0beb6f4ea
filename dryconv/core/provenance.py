"""The project's version (VERSION), the git commit of the checkout and the LIGGGHTS version:
recorded in every params.json and summary.json, printed by `make version`."""

import os
import subprocess

from dryconv.core.paths import ROOT


def project_version():
    with open(os.path.join(ROOT, "VERSION")) as f:
        return f.read().strip()


def git_commit():
    """The checkout's commit, with '+dirty' when it has uncommitted changes; None outside git."""
    try:
        commit = subprocess.run(
            ["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        return None
    return (commit + ("+dirty" if dirty else "")) if commit else None


def liggghts_version():
    """The installed LIGGGHTS library's Debian version, or None where it was not installed
    from Debian."""
    try:
        out = subprocess.run(
            ["dpkg-query", "-W", "-f=${Version}", "libliggghts-dev"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None


def provenance():
    """What produced a record: version, commit, LIGGGHTS."""
    return {
        "dryconv_version": project_version(),
        "git_commit": git_commit(),
        "liggghts_version": liggghts_version(),
    }


def main(argv):
    if argv and argv[0] in ("-h", "--help"):
        print(
            "usage: python3 -m dryconv version\n\nPrints the version, commit and LIGGGHTS "
            "version that a case records."
        )
        return 0
    for key, value in provenance().items():
        print(f"{key}: {value}")
    return 0
