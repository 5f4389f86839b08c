"""Which code made a result: the checkout's commit, for campaign manifests, checkpoints
and reports."""

from __future__ import annotations

import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def git_revision(short: bool = False) -> str:
    """HEAD's commit, with '+dirty' if tracked files differ from it; 'unknown' outside a
    git checkout (an installed copy, or no git on the machine)."""
    try:
        head = ["rev-parse", "--short", "HEAD"] if short else ["rev-parse", "HEAD"]
        rev = _git(head)
        dirty = _git(["status", "--porcelain", "--untracked-files=no"])
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return rev + ("+dirty" if dirty else "")


def _git(args: list[str]) -> str:
    return subprocess.run(
        ["git", "-C", str(REPO), *args], capture_output=True, text=True, timeout=10, check=True
    ).stdout.strip()
