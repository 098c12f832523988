"""How many local worker processes a campaign may start: no more than the cores it may run on,
nor than the memory available holds at :data:`WORKER_MEMORY_BYTES` a worker."""

import os

from edt_tools.inputs.scenario import ScenarioError

WORKER_MEMORY_BYTES = 400 * 1024**2
"""Memory a worker process needs: its resident size after flying runs with the IGRF field and
numba's compiled code, with a margin (docs/faults.md has the measurement)."""
MAX_WORKERS = 256


def available_memory_bytes() -> int:
    """MemAvailable of /proc/meminfo (the memory a new process can have without swapping)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def check_worker_count(workers: int | None) -> int:
    """``--workers`` (default: the cap), refused above the cores or the memory available."""
    cores, memory = usable_cores(), available_memory_bytes()
    cap = max(1, min(MAX_WORKERS, cores, memory // WORKER_MEMORY_BYTES))
    if workers is None:
        return cap
    if workers > cap:
        raise ScenarioError(f"--workers: at most {cap} here ({cores} cores, {memory / 1024**3:.1f} GB "
                            f"available at {WORKER_MEMORY_BYTES // 1024**2} MB a worker), got {workers}")
    return workers
