"""Benchmarks (``python -m pipeline.bench <name>``, see :mod:`pipeline.bench.__main__`)."""

from __future__ import annotations

import multiprocessing
import platform
from pathlib import Path
from typing import Any


def machine() -> dict[str, Any]:
    """The machine a benchmark ran on: CPU model, logical cores, Python, numpy and platform."""
    import numpy as np

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "logical_cores": multiprocessing.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "platform": platform.platform()}
