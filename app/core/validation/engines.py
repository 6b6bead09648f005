"""The independent engines and their versions.

MuJoCo (package ``mujoco``, distributed as ``mujoco-core``) is a test extra, not a runtime
dependency: :func:`mujoco` returns the module or ``None``, and a case that needs it then
returns its rows with the verdict ``not run`` and :data:`MUJOCO_MISSING` as the reason.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import platform
from types import ModuleType

from .rows import Engine

MUJOCO_MISSING = "MuJoCo (pip install mujoco-core, part of the project's test extra)"

_ENGINES = (
    ("MuJoCo", "mujoco"),
    ("NumPy", "numpy"),
    ("SciPy", "scipy"),
    ("SymPy", "sympy"),
)


def mujoco() -> ModuleType | None:
    """The mujoco module, or None where it is not installed."""
    try:
        return importlib.import_module("mujoco")
    except ImportError:
        return None


def versions() -> list[Engine]:
    """Python and every engine the report uses, with its version (None: not installed)."""
    out = [Engine(name="Python", version=platform.python_version())]
    for name, module in _ENGINES:
        try:
            version = getattr(importlib.import_module(module), "__version__", None)
        except ImportError:
            version = None
        out.append(Engine(name=name, version=version))
    return out
