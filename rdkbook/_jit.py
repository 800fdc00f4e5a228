"""numba, imported with a writable cache directory (the compiled planner kernels are cached).

numba caches compiled functions next to their module (``__pycache__``) when it can write there.
An installed package's directory often cannot be written; then ``NUMBA_CACHE_DIR`` is set to
``~/.cache/rdkbook/numba`` (or ``$XDG_CACHE_HOME/rdkbook/numba``) before numba is imported, so the
first call's compile time is paid once per machine, not once per process.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["njit", "cache_dir"]


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".rdkbook-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        return True
    except OSError:
        return False


def cache_dir() -> str | None:
    """The directory numba caches in: ``NUMBA_CACHE_DIR`` if set, else ``None`` (next to the code)."""
    return os.environ.get("NUMBA_CACHE_DIR")


if "NUMBA_CACHE_DIR" not in os.environ and not _writable(Path(__file__).resolve().parent / "__pycache__"):
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    os.environ["NUMBA_CACHE_DIR"] = str(base / "rdkbook" / "numba")

from numba import njit  # noqa: E402  (after the cache directory is settled)
