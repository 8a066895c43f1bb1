"""The kernel library: Taichi (the default) or Quadrants, chosen once per process.

Every kernel module writes ``from ..kernel_lib import ti`` instead of ``import taichi as ti``.
Quadrants (PyPI ``quadrants``, extra ``ibfsi[quadrants]``) is a maintained fork of Taichi
1.7 that runs the same kernel language (``@ti.kernel``, ``ti.func``, ``ti.static``,
``ti.grouped``, ``ti.types.ndarray``), so the kernels are written once for both.

A ``@ti.kernel`` is bound to its library when its module is imported, so the library is fixed
at the first ``from ..kernel_lib import ti`` of the process.  Which one:

1. ``select(name)`` called before that (``backend.init`` does it for ``backend.kernels``, and
   ``Simulation`` does it first thing, before any check imports a kernel module);
2. else the environment variable ``IBFSI_KERNELS`` (``taichi`` | ``quadrants``), which is how
   the whole test suite runs under Quadrants: ``IBFSI_KERNELS=quadrants pytest``;
3. else ``taichi``.

Asking for the other library after the kernels are bound is an error that says so: a Python
process cannot hold kernels of both.

Quiet unless asked: the library's banner at import (``[Taichi] version ...``) and its
``Starting on arch=...`` line at ``ti.init`` are printed only when :func:`verbose` is on
(``ibfsi run --verbose``, :func:`set_verbose`, or ``IBFSI_VERBOSE=1`` in the environment);
``ENABLE_TAICHI_HEADER_PRINT`` / ``ENABLE_QUADRANTS_HEADER_PRINT`` set by the user still win
for the banner.
"""

from __future__ import annotations

import importlib
import importlib.util
import os

LIBRARIES = ("taichi", "quadrants")
KERNELS = ("auto",) + LIBRARIES   # the values of backend.kernels ("auto": as chosen above)
ENV = "IBFSI_KERNELS"
_PIP = {"taichi": "pip install taichi", "quadrants": "pip install 'ibfsi[quadrants]'"}
VERBOSE_ENV = "IBFSI_VERBOSE"
_BANNER_ENV = {"taichi": "ENABLE_TAICHI_HEADER_PRINT", "quadrants": "ENABLE_QUADRANTS_HEADER_PRINT"}
_verbose: bool | None = None   # set_verbose(); None: IBFSI_VERBOSE decides

_selected: str | None = None   # set by select() before the library is bound
_module = None                 # the bound library (taichi or quadrants module)


def _from_env() -> str:
    name = os.environ.get(ENV, "").strip().lower() or "taichi"
    if name not in LIBRARIES:
        raise ValueError(f"{ENV}={name!r} is not one of {', '.join(LIBRARIES)}")
    return name


def available(name: str) -> bool:
    """Whether the library ``name`` can be imported (without importing it)."""
    return importlib.util.find_spec(name) is not None


def bound() -> str | None:
    """The library the kernels are bound to, or None while no kernel module is imported."""
    return None if _module is None else _module.__name__.split(".")[0]


def name() -> str:
    """The library in use (bound or, if not yet bound, the one that will be)."""
    return bound() or _selected or _from_env()


def resolve(kernels: str) -> str:
    """The library that ``backend.kernels = kernels`` means in this process."""
    if kernels not in KERNELS:
        raise ValueError(f"backend.kernels: {kernels!r} is not one of {', '.join(KERNELS)}")
    return name() if kernels == "auto" else kernels


def select(kernels: str) -> str:
    """Choose the library for this process (``backend.kernels``); returns its name.

    Raises ``ValueError`` naming the key when the library is not installed, or when the
    kernels are already bound to the other one."""
    global _selected
    lib = resolve(kernels)
    current = bound()
    if current is not None and current != lib:
        raise ValueError(
            f"backend.kernels: {lib!r} was asked for, but this Python process already bound its "
            f"kernels to {current!r} (a process holds one kernel library); run it in a new "
            f"process (ibfsi run does), or start Python with {ENV}={lib}")
    if not available(lib):
        raise ValueError(f"backend.kernels: {lib!r} is not installed ({_PIP[lib]})")
    _selected = lib
    return lib


def set_verbose(on: bool = True) -> None:
    """Print the kernel library's banner and start-up lines (``ibfsi run --verbose``); call it
    before the library is imported (the banner is printed at import)."""
    global _verbose
    _verbose = bool(on)


def verbose() -> bool:
    """Whether the kernel library may print its banner and info messages: :func:`set_verbose`,
    else ``IBFSI_VERBOSE`` (anything but empty or 0), else no."""
    if _verbose is not None:
        return _verbose
    return os.environ.get(VERBOSE_ENV, "").strip() not in ("", "0")


def library():
    """The kernel library module, importing (binding) it on first use; its import banner is
    printed only when :func:`verbose` is on (or the user's own environment asks for it)."""
    global _module
    if _module is None:
        lib = name()
        env = _BANNER_ENV[lib]
        quiet = not verbose() and env not in os.environ
        if quiet:
            os.environ[env] = "0"
        try:
            _module = importlib.import_module(lib)
        finally:
            if quiet:
                os.environ.pop(env, None)
    return _module


def version() -> str:
    """Version of the bound library, e.g. '1.7.4' (Taichi) or '1.3.3' (Quadrants)."""
    return ".".join(str(v) for v in getattr(library(), "__version__", ("?",)))


def __getattr__(attr: str):
    # ``from ibfsi.kernel_lib import ti`` binds the library (PEP 562 module __getattr__).
    if attr == "ti":
        return library()
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")
