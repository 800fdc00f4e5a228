"""The compiled kernels: numba, imported only when a kernel first runs, or their ahead-of-time build.

``njit`` is numba's, deferred: decorating a function only records it (a :class:`Kernel`).  The
first call of a module's kernel binds every kernel of that module (:func:`load`) to compiled code:

- the module's **ahead-of-time build**, when ``rdkbook warmup`` has made one for the module's current
  source (:func:`build_ahead`: numba's ``pycc`` compiles the kernels, with the argument types numba
  compiled them for, into an extension module in the cache).  numba itself is then not imported at
  all: its import and its compiler's start take about a second and 130 MB, longer than a cold query
  on the 20 × 20 m field.  Each call checks that its arguments have the types the build was made
  for (dtype, dimensions, contiguity: the build does not check them itself);
- otherwise **numba's JIT**: every kernel of the module is handed to ``numba.njit`` at once and put
  back in the module under its name, so kernels calling each other see numba's dispatchers, as with
  a plain ``@numba.njit``; the first call compiles, or loads the compiled code from numba's cache.
  Arguments the ahead-of-time build was not made for switch the module to this too.

A *numpy twin* (:func:`numpy_twin`) is a numpy function that returns exactly what a kernel returns
(the tests prove it): until the kernel's module is bound, calls whose inputs the twin takes
(``fits``) run the twin, so a small map's configuration space needs no compiled code.

numba caches compiled functions next to their module (``__pycache__``) when it can write there;
otherwise ``NUMBA_CACHE_DIR`` is set to ``~/.cache/rdkbook/numba`` (or
``$XDG_CACHE_HOME/rdkbook/numba``) before numba is imported, so the first call's compile time is paid
once per machine, not once per process.  The ahead-of-time builds live in the same folder.
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from pathlib import Path

__all__ = ["njit", "numpy_twin", "cache_dir", "Kernel", "kernel_names", "loaded", "load", "cold", "build_ahead",
           "ahead_path", "ahead_built", "warm_up"]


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
    """A function for numba, compiled when first needed (see the module docstring).

    Attributes
    ----------
    py_func : callable
        The Python function.
    options : dict
        What ``numba.njit`` is given (``cache=True``, ``inline=…``).
    dispatcher : numba dispatcher or None
        numba's, once the module is bound to numba's JIT.
    ahead : list of (callable, spec)
        The functions of the ahead-of-time build, one per set of argument types it was made for.
    twin : (callable, callable) or None
        A numpy twin and the test of the inputs it takes.
    """

    def __init__(self, py_func: Callable, options: dict) -> None:
        functools.update_wrapper(self, py_func)
        self.py_func = py_func
        self.options = options
        self.module = py_func.__module__
        self.dispatcher = None
        self.ahead: list[tuple[Callable, list]] = []
        self.twin: tuple[Callable, Callable[..., bool]] | None = None

    def __call__(self, *args):
        if self.dispatcher is not None:
            return self.dispatcher(*args)
        if self.module not in _BOUND:
            if self.twin is not None and self.twin[1](*args):
                return self.twin[0](*args)
            load(self.module)
            if self.dispatcher is not None:
                return self.dispatcher(*args)
        for function, specs in self.ahead:
            if len(args) == len(specs) and all(map(_accepts, specs, args)):
                return function(*args)
        load(self.module, ahead=False)  # types the ahead-of-time build was not made for: numba compiles them
        return self.dispatcher(*args)

    def __repr__(self) -> str:
        state = _BOUND.get(self.module, "not loaded")
        return f"<kernel {self.module}.{self.__name__} ({state})>"


#: Every kernel by module and name, in the order they were defined.
_KERNELS: dict[tuple[str, str], Kernel] = {}
#: What each loaded module's kernels are bound to: ``"ahead"`` or ``"jit"``.
_BOUND: dict[str, str] = {}


def njit(*args, **options):
    """``@njit`` or ``@njit(cache=True, …)``: record a function for numba (:class:`Kernel`)."""
    def record(func: Callable) -> Kernel:
        kernel = Kernel(func, options)
        _KERNELS[(func.__module__, func.__name__)] = kernel
        return kernel

    if args and callable(args[0]) and not options:
        return record(args[0])
    return record


def kernel_names(module: str) -> list[str]:
    """The kernels of ``module``, in the order they were defined."""
    return [name for (m, name) in _KERNELS if m == module]


def _kernels_of(module: str) -> list[Kernel]:
    return [k for (m, _), k in _KERNELS.items() if m == module]


def loaded(module: str) -> str | None:
    """What the kernels of ``module`` are bound to: ``"ahead"``, ``"jit"``, or ``None`` (not yet)."""
    return _BOUND.get(module)


def load(module: str, ahead: bool = True) -> None:
    """Bind the kernels of ``module`` to compiled code: its ahead-of-time build for the current source
    if there is one (and ``ahead``), else numba's JIT (numba imported; each kernel compiles, or loads
    from numba's cache, on its first call; the module's names then point at numba's dispatchers)."""
    bound = _BOUND.get(module)
    if bound == "jit" or (bound == "ahead" and ahead):
        return
    if module not in sys.modules:  # its kernels are recorded when it is imported
        __import__(module)
    kernels = _kernels_of(module)
    if ahead and bound is None:
        build = _load_ahead(module)
        if build is not None:
            for kernel in kernels:
                kernel.ahead = build.get(kernel.__name__, [])
            _BOUND[module] = "ahead"
            return
    from numba import njit as numba_njit

    for kernel in kernels:
        kernel.dispatcher = numba_njit(**kernel.options)(kernel.py_func)
    namespace = sys.modules[module]
    for kernel in kernels:
        setattr(namespace, kernel.__name__, kernel.dispatcher)
    _BOUND[module] = "jit"


def cold(module: str, names) -> bool | None:
    """Whether the kernels ``names`` of ``module`` will compile on their first call (seconds each):
    neither an ahead-of-time build nor numba's cache holds them for the module's current source;
    ``None`` when numba's cache cannot be read this way.  Binds the module (:func:`load`)."""
    load(module)
    if _BOUND[module] == "ahead":
        return False
    try:
        for name in names:
            if not _KERNELS[(module, name)].dispatcher._cache._cache_file._load_index():
                return True
    except Exception:  # noqa: BLE001  (numba's cache internals moved: cannot tell)
        return None
    return False


def numpy_twin(module: str, name: str, fits: Callable[..., bool]):
    """``@numpy_twin("rdkbook.planning._kernels", "squared_edt", fits=…)``: a numpy function returning
    exactly what that kernel returns, run in its place while the module is not bound to compiled
    code and ``fits(*args)`` says the inputs are small enough for it."""
    def register(func: Callable) -> Callable:
        if module not in sys.modules:
            __import__(module)
        _KERNELS[(module, name)].twin = (func, fits)
        return func

    return register


# ---------------------------------------------------------------------- ahead-of-time builds
def ahead_path(module: str) -> Path:
    """Where the ahead-of-time build of ``module``'s kernels for its current source lives: in the
    cache folder, named by a hash of the module's source, numba's and numpy's versions, Python's and
    the machine's."""
    source = Path(sys.modules[module].__file__)
    stat = source.stat()
    key = (module, str(source), stat.st_mtime_ns, stat.st_size, cache_dir())
    if key not in _AHEAD_PATHS:  # once per process and source: `rdkbook plan` asks three times
        _AHEAD_PATHS[key] = _ahead_path(source)
    return _AHEAD_PATHS[key]


#: :func:`ahead_path` by module, its source file's path, modification time and size, and the cache folder.
_AHEAD_PATHS: dict[tuple, Path] = {}


def _ahead_path(source: Path) -> Path:
    import hashlib
    import importlib.util
    import platform
    from importlib.machinery import EXTENSION_SUFFIXES

    digest = hashlib.sha256(source.read_bytes())
    for package, version_file in (("numba", "_version.py"), ("numpy", "version.py")):  # the compiler, the array ABI
        found = importlib.util.find_spec(package)
        if found is not None and found.origin:
            version = Path(found.origin).with_name(version_file)
            digest.update(version.read_bytes() if version.exists() else found.origin.encode())
    digest.update(f"{sys.version}|{platform.machine()}|{platform.system()}".encode())
    folder = Path(cache_dir()) if cache_dir() else source.parent / "__pycache__"
    return folder / f"{source.stem}.ahead-{digest.hexdigest()[:16]}{EXTENSION_SUFFIXES[0]}"


def ahead_built(module: str) -> bool:
    """Whether an ahead-of-time build of ``module``'s kernels exists for its current source (the
    module is imported; numba is not)."""
    if module not in sys.modules:
        __import__(module)
    path = ahead_path(module)
    return path.exists() and path.with_suffix(".json").exists()


def _extension_name(module: str) -> str:
    return module.replace(".", "_") + "_ahead"


def _load_ahead(module: str) -> dict[str, list[tuple[Callable, list]]] | None:
    """The functions of the module's ahead-of-time build by kernel, each with its argument types, or ``None``."""
    import json

    try:
        path = ahead_path(module)
        specs = json.loads(path.with_suffix(".json").read_text())
        from importlib.machinery import ExtensionFileLoader
        from importlib.util import module_from_spec, spec_from_file_location

        name = _extension_name(module)
        spec = spec_from_file_location(name, path, loader=ExtensionFileLoader(name, str(path)))
        extension = module_from_spec(spec)
        spec.loader.exec_module(extension)
        return {kernel: [(getattr(extension, f"{kernel}__{i}"), args) for i, args in enumerate(signatures)]
                for kernel, signatures in specs.items()}
    except (OSError, ImportError, ValueError, AttributeError):
        return None


def _spec(t) -> list:
    """What an argument of numba type ``t`` must be (checked by :func:`_accepts`)."""
    from numba.core import types
    from numba.np.numpy_support import as_dtype

    if isinstance(t, types.Array):
        return ["array", as_dtype(t.dtype).str, t.ndim, t.layout]
    if isinstance(t, types.BaseTuple):
        return ["tuple", [_spec(x) for x in t.types]]
    if isinstance(t, types.Boolean):
        return ["bool"]
    if isinstance(t, types.Integer):
        return ["int", as_dtype(t).str]
    if isinstance(t, types.Float):
        return ["float", as_dtype(t).str]
    raise TypeError(f"no ahead-of-time build for arguments of type {t}")


def _accepts(spec: list, value) -> bool:
    """Whether ``value`` is what the ahead-of-time build takes for an argument of ``spec``: the
    dtype, dimensions and contiguity of an array, the kind of a scalar (the build would misread
    anything else without a word)."""
    import numpy as np

    kind = spec[0]
    if kind == "array":
        # dtypes compared as objects: an array's dtype.str is a new string each time (most of a
        # check's time, and a warm re-plan makes about 900 checks)
        if not (isinstance(value, np.ndarray) and value.ndim == spec[2] and value.dtype == _dtype(spec[1])):
            return False
        flags = value.flags
        return flags.aligned and (spec[3] != "C" or flags.c_contiguous) and (spec[3] != "F" or flags.f_contiguous)
    if kind == "tuple":
        return isinstance(value, tuple) and len(value) == len(spec[1]) and all(map(_accepts, spec[1], value))
    if kind == "bool":
        return isinstance(value, (bool, np.bool_))
    if kind == "int":
        return (type(value) is int or (isinstance(value, np.integer) and value.dtype == _dtype(spec[1])))
    return type(value) is float or (isinstance(value, np.floating) and value.dtype == _dtype(spec[1]))


@functools.lru_cache(maxsize=None)
def _dtype(text: str):
    """The numpy dtype of a spec's ``dtype.str`` (``"<i8"``)."""
    import numpy as np

    return np.dtype(text)


def build_ahead(module: str) -> Path:
    """Compile the kernels of ``module`` ahead of time (numba's ``pycc``) into :func:`ahead_path`, for
    every set of argument types numba's JIT has compiled each for in this process (run the work
    first: every kernel called from Python must have been called).  Older builds of the module are
    removed.  Raises ``RuntimeError`` when no build can be made (no C compiler, ``pycc`` gone from
    numba)."""
    import json
    import shutil
    import tempfile
    import warnings

    load(module, ahead=False)
    called = [k for k in _kernels_of(module) if k.dispatcher.nopython_signatures]
    path = ahead_path(module)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc is pending deprecation
            from numba.core import types
            from numba.pycc import CC

            specs = {}
            with tempfile.TemporaryDirectory(prefix="rdkbook-ahead-") as tmp:
                cc = CC(_extension_name(module))
                cc.output_dir = tmp
                cc.verbose = False
                for kernel in called:
                    # a literal argument type comes from a call inside compiled code, never from Python
                    signatures = [sig for sig in kernel.dispatcher.nopython_signatures
                                  if not any(isinstance(t, types.Literal) for t in sig.args)]
                    specs[kernel.__name__] = [[_spec(t) for t in sig.args] for sig in signatures]
                    for i, signature in enumerate(signatures):
                        cc.export(f"{kernel.__name__}__{i}", signature)(kernel.py_func)
                cc.compile()
                built = next(Path(tmp).glob(f"{_extension_name(module)}*"))
                path.parent.mkdir(parents=True, exist_ok=True)
                for old in path.parent.glob(f"{Path(sys.modules[module].__file__).stem}.ahead-*"):
                    old.unlink()
                partial = path.with_name(path.name + f".{os.getpid()}.part")
                shutil.copyfile(built, partial)
                path.with_suffix(".json").write_text(json.dumps(specs))
                os.replace(partial, path)
    except Exception as exc:  # noqa: BLE001  (a compiler, setuptools or pycc missing: say what)
        raise RuntimeError(f"no ahead-of-time build of {module}: {type(exc).__name__}: {exc}") from exc
    return path


# ---------------------------------------------------------------------- warming up (``rdkbook warmup``)
def _call(work: str) -> None:
    """Call ``work``, a function named ``"package.module:function"``."""
    import importlib

    module, name = work.split(":")
    getattr(importlib.import_module(module), name)()


def warm_up(module: str, work: str, ahead: bool = True, force: bool = False) -> dict:
    """Compile the kernels of ``module`` once per install, as ``rdkbook warmup`` does.

    ``work`` (``"package.module:function"``) calls every kernel of ``module`` that Python calls, with
    the argument types it calls them with.  It runs under numba's JIT (compiling into numba's cache, or
    loading from there); then, with ``ahead``, it runs again in a fresh process that makes the
    ahead-of-time build of the same kernels for the same argument types (:func:`build_ahead`: a fresh
    process, so that numba knows only the calls from Python, not those between kernels).

    With ``ahead`` and an ahead-of-time build already there for the module's current source and these
    versions of numba, numpy and Python (:func:`ahead_built`, the build's key), nothing is compiled
    unless ``force``: the build would be the same.

    Returns ``{"kernels": names, "ahead": path or None, "ahead_error": why not or None,
    "already_built": bool}``.
    """
    import subprocess

    if module not in sys.modules:
        __import__(module)
    if ahead and not force and ahead_built(module):
        return {"kernels": kernel_names(module), "ahead": str(ahead_path(module)), "ahead_error": None,
                "already_built": True}
    load(module, ahead=False)
    _call(work)
    out = {"kernels": kernel_names(module), "ahead": None, "ahead_error": None, "already_built": False}
    if ahead:
        code = f"from rdkbook._jit import _build_ahead_by\nprint(_build_ahead_by({module!r}, {work!r}))"
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
        if proc.returncode == 0:
            out["ahead"] = proc.stdout.strip().splitlines()[-1]
        else:
            lines = proc.stderr.strip().splitlines()
            out["ahead_error"] = lines[-1] if lines else f"the build exited with status {proc.returncode}"
    return out


def _build_ahead_by(module: str, work: str) -> str:
    """The ahead-of-time build of :func:`warm_up`, in a process of its own: the kernels loaded from
    numba's cache by ``work``, then built (:func:`build_ahead`); returns the build's path."""
    load(module, ahead=False)
    _call(work)
    return str(build_ahead(module))
