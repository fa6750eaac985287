"""Resource guards: a request that cannot fit this machine's memory is refused before it allocates.

The stages estimate the memory a job needs from its sizes (numbers of disks, grid points,
wavevectors, histogram bins) before they allocate it, and :func:`check_memory` refuses an
estimate above the memory this process may use (:func:`memory_limit`) with a
:class:`~fracpack.errors.ConfigError` that states the estimate, the limit and the field
to change. The per-item costs are measured peaks with a margin, not exact counts: the
guard is meant to turn a request that would die (a MemoryError traceback, the OOM
killer, a swapping machine) into a sentence, not to budget a job to the byte.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import ConfigError

#: cgroup files that may cap this process's memory below the machine's (v2, then v1)
CGROUP_LIMITS = ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes")


def memory_limit() -> int:
    """Bytes this process may use: the machine's physical memory, or its cgroup's cap if lower."""
    limit = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    for path in CGROUP_LIMITS:
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            limit = min(limit, int(text))
    return limit


def size_text(nbytes: float) -> str:
    """'7.28 TiB': a byte count in binary units."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(nbytes) < 1024 or unit == "PiB":
            return f"{nbytes:.3g} {unit}" if unit != "B" else f"{int(nbytes)} B"
        nbytes /= 1024.0
    raise AssertionError("unreachable")


def check_memory(what: str, estimate: float, detail: str, advice: str) -> None:
    """Raise :class:`ConfigError` if ``estimate`` bytes exceed :func:`memory_limit`.

    Parameters
    ----------
    what : str
        The request, with the field and its value ("N = 1000000000000").
    estimate : float
        Estimated peak bytes of the request.
    detail : str
        What the estimate is made of ("1600 B a disk").
    advice : str
        The allowed range of the field on this machine ("N must be at most about 1.2e7").
    """
    limit = memory_limit()
    if estimate > limit:
        raise ConfigError(f"{what} needs about {size_text(estimate)} of memory ({detail}), more "
                          f"than the {size_text(limit)} of this machine: {advice}")
