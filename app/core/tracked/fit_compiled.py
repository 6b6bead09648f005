"""Which fit kernel answers a batch: the compiled one (:mod:`.fit_kernel_jit`) once it is
ready, else the numpy one (:mod:`.fit_kernel`); both give the same arrays.

``STUDIO_FIT_KERNEL`` (``Settings.fit_kernel``): ``auto`` - numba when it imports.  The first
batch starts the compilation (a load from numba's cache after the first run, ~1 s; a compile,
~15 s, otherwise) in a background thread and the numpy kernel answers until it is done, so no
request waits for the compiler.  ``numpy`` - the numpy kernel always.  numba's cache goes next
to the source, or, where that is read-only (an installed image), under the data directory.
"""

from __future__ import annotations

import importlib
import logging
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

from .fit_kernel import kernel as numpy_kernel

__all__ = ["batch_kernel", "cache_folder", "compile_seconds", "kernel_name", "select", "warm"]

log = logging.getLogger(__name__)
_lock = threading.Lock()
_choice: str | None = None  # "auto" or "numpy"; None: not read from the settings yet
_compiled = None  # fit_kernel_jit.fit_rows once it is compiled
_thread: threading.Thread | None = None
_seconds: float | None = None  # how long the compilation (or the cache load) took
_failure: str | None = None  # why the compiled kernel is not there (no numba, compile error)


def batch_kernel(mech, q, pipe, mode: str, tol: float, angle_tol: float) -> dict:
    """:func:`.fit_kernel.kernel` (without ``details``) of joint rows q (N, 6), from the
    compiled kernel when it is ready."""
    fn = _compiled if _compiled is not None and _choice == "auto" else _ready()
    if fn is None:
        return numpy_kernel(mech, q, pipe, mode, tol, angle_tol)
    return fn(mech, q, pipe, mode, tol, angle_tol)


def kernel_name() -> str:
    """``numba`` or ``numpy``: the kernel a batch gets now."""
    return "numba" if _ready() is not None else "numpy"


def select(name: str | None) -> None:
    """Use ``auto`` or ``numpy`` from now on (None: the settings' choice again)."""
    global _choice
    if name not in (None, "auto", "numpy"):
        raise ValueError(f"fit kernel must be 'auto' or 'numpy', got {name!r}")
    _choice = name


def warm(wait: bool = True) -> float | None:
    """Compile the kernel (in the background unless ``wait``); the seconds it took, None while
    it runs or where there is no compiled kernel (numba missing or ``numpy`` chosen)."""
    global _thread
    if _settings_choice() != "auto":
        return None
    with _lock:
        if _thread is None:
            _thread = threading.Thread(target=_compile, name="fit-kernel-compile", daemon=True)
            _thread.start()
    if wait:
        _thread.join()
    return _seconds


def compile_seconds() -> float | None:
    """How long the compilation (or the cache load) took; None before it is done."""
    return _seconds


def _settings_choice() -> str:
    global _choice
    if _choice is None:
        from app.core.config import get_settings

        _choice = get_settings().fit_kernel
    return _choice


def _ready():
    """The compiled kernel, or None (starting its compilation on first use)."""
    if _settings_choice() != "auto":
        return None
    if _compiled is None and _thread is None:
        warm(wait=False)
    return _compiled


def _compile() -> None:
    global _compiled, _seconds, _failure
    t0 = time.perf_counter()
    try:
        _use_writable_cache()
        fit_kernel_jit = importlib.import_module(".fit_kernel_jit", __package__)  # numba
        from .mechanism import Mechanism
        from .pipes import Pipe

        fit_kernel_jit.fit_rows(Mechanism(), [[0.0] * 6], Pipe(diameter=0.3), "resting", 0.0, 0.0)
    except ImportError as exc:
        _failure = f"numba is not installed ({exc})"
        return
    except Exception as exc:  # a compiler failure must not take the numpy kernel down with it
        _failure = f"{type(exc).__name__}: {exc}"
        log.warning("fit kernel: numba compilation failed, the numpy kernel answers: %s", exc)
        return
    _seconds = time.perf_counter() - t0
    _compiled = fit_kernel_jit.fit_rows
    log.info("fit kernel: numba kernel ready in %.1f s", _seconds)


def _use_writable_cache() -> None:
    """Point numba at :func:`cache_folder` (before it is imported, or have it re-read)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    from app.core.config import get_settings

    folder = cache_folder(Path(__file__).resolve().parent, Path(get_settings().data_dir))
    if folder is not None:
        os.environ["NUMBA_CACHE_DIR"] = str(folder)
        if "numba" in sys.modules:  # imported before us: have it read the variable again
            sys.modules["numba"].core.config.reload_config()


def cache_folder(package: Path, data_dir: Path) -> Path | None:
    """Where numba's cache goes: None for numba's default (``__pycache__`` beside the
    source) where ``package`` is writable, else ``numba-cache`` in the data directory, else
    a private folder in the temporary directory (None if neither can be had)."""
    cache = package / "__pycache__"
    if os.access(cache if cache.is_dir() else package, os.W_OK):
        return None
    for target in (
        data_dir / "numba-cache",
        Path(tempfile.gettempdir()) / f"locomotion-studio-numba-{os.getuid()}",
    ):
        try:
            target.mkdir(parents=True, exist_ok=True, mode=0o700)
        except OSError:
            continue
        # the cache holds pickled code: only a folder of our own that we may write
        if target.stat().st_uid == os.getuid() and os.access(target, os.W_OK):
            return target.resolve()
    return None
