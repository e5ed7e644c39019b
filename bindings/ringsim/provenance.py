"""Where a result came from: the software build and the machine."""

from __future__ import annotations

import platform

from ringsim import _core


def cpu_model() -> str:
    """The CPU's model name (Linux), else what the platform module knows."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def software() -> str:
    """ringsim's version and the git commit its core was built from."""
    return f"ringsim {_core.__version__} (git {_core.__git_commit__})"
