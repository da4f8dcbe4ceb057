"""``njit`` that imports numba on a kernel's first call, not when its module is imported.

The blocks' modules also hold the campaign's config sections, so validating a campaign
(``harness plan``, the pytest plugin, ``harness run`` before it flies) imports them; with
this decorator that costs no numba import (a few tenths of a second). A kernel is the
same ``numba.njit(**options)`` dispatcher, made on its first call: the same compiled
code, the same on-disk cache (numba keys it by the function's file, name and line).

Kernels that call other kernels: numba resolves a callee through the caller's module
globals when it compiles the caller, and needs a real dispatcher there. So before a
kernel's first call, every lazy kernel its code names (and it itself, for recursion)
is made into its dispatcher and rebound in the module's globals, and so is the kernel
itself: Python code of that module then calls the dispatcher directly (a module that
imported the kernel by name calls through this wrapper, a quarter of a microsecond).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any


def njit(**options: Any) -> Callable[[Callable[..., Any]], LazyKernel]:
    """``numba.njit(**options)``, applied on the kernel's first call."""

    def wrap(fn: Callable[..., Any]) -> LazyKernel:
        return LazyKernel(fn, options)

    return wrap


class LazyKernel:
    """A function to compile with ``numba.njit(**options)`` when it is first needed."""

    def __init__(self, fn: Callable[..., Any], options: dict[str, Any]) -> None:
        self.py_func = fn
        self.options = options
        self._dispatcher: Any = None
        functools.update_wrapper(self, fn)

    @property
    def dispatcher(self) -> Any:
        """The numba dispatcher (made on first use; its callees made and rebound)."""
        if self._dispatcher is None:
            from numba import njit as numba_njit

            self._dispatcher = numba_njit(**self.options)(self.py_func)
            names = self.py_func.__globals__
            if names.get(self.py_func.__name__) is self:
                names[self.py_func.__name__] = self._dispatcher  # the module's own calls
            for name in _names(self.py_func.__code__):
                value = names.get(name)
                if isinstance(value, LazyKernel):
                    names[name] = value.dispatcher  # a callee: compiled into this kernel
        return self._dispatcher

    @property
    def signatures(self) -> list[Any]:
        """The signatures compiled (or loaded from the cache) so far."""
        return [] if self._dispatcher is None else list(self._dispatcher.signatures)

    def __call__(self, *args: Any) -> Any:
        return self.dispatcher(*args)


def _names(code: Any) -> set[str]:
    """Global names a code object and the code objects nested in it use."""
    found = set(code.co_names)
    for const in code.co_consts:
        if hasattr(const, "co_names"):
            found |= _names(const)
    return found
