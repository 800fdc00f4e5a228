"""numba, imported when a compiled function is first called, with a writable cache directory.

``njit`` is numba's, deferred: decorating a function only records it, and numba (half a second to
import, and as much again to load its compiler the first time anything runs) is imported by the
first call of a recorded function.  Then every recorded function of that module is handed to
``numba.njit`` at once and put back in the module under its name, so compiled functions calling
each other see numba's dispatchers, as with a plain ``@numba.njit``; the first call compiles, or
loads the compiled code from numba's cache.  Importing the planner therefore costs no numba, and a
call that never runs a kernel — a small map planned by the eager engine — never loads it.

A *numpy twin* (:func:`numpy_twin`) is a numpy function that returns exactly what a kernel returns
(the tests prove it): until numba is loaded for the kernel's module, calls whose inputs the twin
takes (``fits``) run the twin instead, so a small map's configuration space needs no compiler.

numba caches compiled functions next to their module (``__pycache__``) when it can write there.
An installed package's directory often cannot be written; then ``NUMBA_CACHE_DIR`` is set to
``~/.cache/rdkbook/numba`` (or ``$XDG_CACHE_HOME/rdkbook/numba``) before numba is imported, so the
first call's compile time is paid once per machine, not once per process.
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from pathlib import Path

__all__ = ["njit", "numpy_twin", "cache_dir", "Kernel", "kernel_names", "loaded", "load", "cold"]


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


class Kernel:
    """A function for numba, compiled on its first call (see the module docstring).

    Attributes
    ----------
    py_func : callable
        The Python function.
    options : dict
        What ``numba.njit`` is given (``cache=True``, ``inline=…``).
    dispatcher : numba dispatcher or None
        numba's, once the kernel's module is loaded.
    """

    def __init__(self, py_func: Callable, options: dict) -> None:
        functools.update_wrapper(self, py_func)
        self.py_func = py_func
        self.options = options
        self.dispatcher = None
        self.twin: tuple[Callable, Callable[..., bool]] | None = None

    def __call__(self, *args):
        if self.dispatcher is None:
            if self.twin is not None and self.twin[1](*args):
                return self.twin[0](*args)
            load(self.py_func.__module__)
        return self.dispatcher(*args)

    def __repr__(self) -> str:
        state = "loaded" if self.dispatcher is not None else "not loaded"
        return f"<kernel {self.py_func.__module__}.{self.__name__} ({state})>"


#: The kernels of each module not yet handed to numba.
_PENDING: dict[str, list[Kernel]] = {}
#: Every kernel by module and name (the twins find them here).
_KERNELS: dict[tuple[str, str], Kernel] = {}


def njit(*args, **options):
    """``@njit`` or ``@njit(cache=True, …)``: record a function for numba (:class:`Kernel`)."""
    def record(func: Callable) -> Kernel:
        kernel = Kernel(func, options)
        _PENDING.setdefault(func.__module__, []).append(kernel)
        _KERNELS[(func.__module__, func.__name__)] = kernel
        return kernel

    if args and callable(args[0]) and not options:
        return record(args[0])
    return record


def kernel_names(module: str) -> list[str]:
    """The kernels of ``module``, in the order they were defined."""
    return [name for (m, name) in _KERNELS if m == module]


def loaded(module: str) -> bool:
    """Whether the kernels of ``module`` have been handed to numba."""
    return any(k.dispatcher is not None for (m, _), k in _KERNELS.items() if m == module)


def load(module: str) -> None:
    """Import numba and hand it every kernel of ``module`` (each compiles, or loads from numba's
    cache, on its first call); the module's names then point at numba's dispatchers."""
    pending = _PENDING.pop(module, [])
    if not pending:
        return
    from numba import njit as numba_njit

    for kernel in pending:
        kernel.dispatcher = numba_njit(**kernel.options)(kernel.py_func)
    namespace = sys.modules[module]
    for kernel in pending:
        setattr(namespace, kernel.__name__, kernel.dispatcher)


def cold(module: str, names) -> bool | None:
    """Whether numba's cache lacks compiled code, for the module's current source, of any of the
    kernels ``names`` of ``module`` (their first calls will compile, seconds each); ``None`` when
    numba's cache cannot be read this way.  Loads the module's kernels (:func:`load`)."""
    load(module)
    try:
        for name in names:
            if not _KERNELS[(module, name)].dispatcher._cache._cache_file._load_index():
                return True
    except Exception:  # noqa: BLE001  (numba's cache internals moved: cannot tell)
        return None
    return False


def numpy_twin(module: str, name: str, fits: Callable[..., bool]):
    """``@numpy_twin("rdkbook.planning._kernels", "squared_edt", fits=…)``: a numpy function returning
    exactly what that kernel returns, run in its place while numba is not loaded for its module and
    ``fits(*args)`` says the inputs are small enough for it."""
    def register(func: Callable) -> Callable:
        if module not in sys.modules:
            __import__(module)
        _KERNELS[(module, name)].twin = (func, fits)
        return func

    return register
