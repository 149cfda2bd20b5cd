"""The repository's git state, as recorded beside runs, evaluations and shipped policies."""
from __future__ import annotations

import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def git_commit() -> str:
    """HEAD's commit, or "unknown" (no git, not a checkout)."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    except OSError:
        return "unknown"
    return out or "unknown"


def git_state() -> str:
    """``commit <sha>`` and either ``clean`` or the uncommitted changes (train.py's git.txt)."""
    try:
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True).stdout
    except OSError:
        return "git not available\n"
    return f"commit {git_commit()}\n" + (f"uncommitted changes:\n{dirty}" if dirty.strip() else "clean\n")
