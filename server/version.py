"""The lab software's version, as stored with every session and written into every codebook."""

from __future__ import annotations

import functools
import subprocess
from importlib import metadata
from pathlib import Path


@functools.lru_cache(maxsize=1)
def software_version() -> str:
    """The installed lab software's version (and the git commit when run from a checkout)."""
    try:
        version = metadata.version("shared-dynamic-curves-lab")
    except metadata.PackageNotFoundError:
        version = "unknown"
    commit = ""
    try:
        out = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=Path(__file__).resolve().parent,
                             capture_output=True, text=True, timeout=5)
        commit = out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        pass
    return f"{version} ({commit})" if commit else version
