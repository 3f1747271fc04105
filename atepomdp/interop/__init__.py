"""Bridges to other POMDP libraries: pomdp_py models and gymnasium environments.

They need the optional extra ``interop`` (``pip install 'atepomdp[interop]'``: pomdp-py,
gymnasium); without it, using them raises `InteropError` saying what to install.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from atepomdp.errors import InteropError

INSTALL_HINT = "pip install 'atepomdp[interop]'"


def require(module: str, package: str) -> ModuleType:
    """Import an optional library, or an InteropError naming the package to install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise InteropError(f"{package} is not installed: {INSTALL_HINT}") from None
