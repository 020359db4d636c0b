"""In-process mutants for scripts/mutation_check.py (``--in-process``): no new interpreter per mutant.

The mutated source is executed as a fresh module, then its code is swapped into the objects of the
module already loaded: each function's ``__code__``/defaults, each class's methods, properties and
simple class attributes, and the module's simple globals. Every reference anybody holds (``from m
import f``, a class re-exported by a package) sees the change, because the objects stay the same;
:func:`undo` puts everything back. Only code compiled from the file itself is swapped (not what
``dataclass`` generates). Not for numba kernels: a compiled dispatcher has no ``__code__`` to swap.
"""

from __future__ import annotations

import importlib
import sys
import types
from pathlib import Path

SIMPLE = (int, float, complex, str, bytes, bool, tuple, frozenset, type(None))
_MISSING = object()


def module_name_of(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


class Swap:
    """The changes one mutant made, to undo."""

    def __init__(self, filename: str) -> None:
        self.filename = filename
        self.log: list[tuple[object, str, object]] = []

    def attr(self, obj, name: str, value) -> None:
        self.log.append((obj, name, getattr(obj, name, _MISSING)))
        setattr(obj, name, value)

    def item(self, mapping: dict, key: str, value) -> None:
        self.log.append((mapping, key, mapping.get(key, _MISSING)))
        mapping[key] = value

    def function(self, old: types.FunctionType, new: types.FunctionType) -> None:
        if old.__code__.co_filename != self.filename or new.__code__.co_filename != self.filename:
            return  # generated (dataclass) or imported: not this file's code
        if len(old.__code__.co_freevars) != len(new.__code__.co_freevars):
            raise ValueError(f"{old.__qualname__}: closure changed shape")
        self.attr(old, "__code__", new.__code__)
        self.attr(old, "__defaults__", new.__defaults__)
        self.attr(old, "__kwdefaults__", new.__kwdefaults__)

    def klass(self, old: type, new: type) -> None:
        for name, v in vars(new).items():
            if name in ("__dict__", "__weakref__", "__module__", "__qualname__", "__doc__"):
                continue
            o = vars(old).get(name, _MISSING)
            if isinstance(v, types.FunctionType) and isinstance(o, types.FunctionType):
                self.function(o, v)
            elif isinstance(v, (staticmethod, classmethod)) and type(o) is type(v):
                self.function(o.__func__, v.__func__)
            elif isinstance(v, property) and isinstance(o, property):
                for part in ("fget", "fset", "fdel"):
                    a, b = getattr(o, part), getattr(v, part)
                    if a is not None and b is not None:
                        self.function(a, b)
            elif isinstance(v, type) and isinstance(o, type):
                self.klass(o, v)
            elif isinstance(v, SIMPLE) and (o is _MISSING or isinstance(o, SIMPLE)):
                self.attr(old, name, v)


def apply(module_name: str, path: Path, source: str) -> Swap:
    """Swap ``source`` (a mutant of the file at ``path``) into the loaded module ``module_name``."""
    module = sys.modules.get(module_name) or importlib.import_module(module_name)
    fresh = types.ModuleType(module_name)
    fresh.__file__ = str(path)
    fresh.__package__ = module.__package__
    sys.modules[module_name], saved = fresh, module  # a module that imports itself sees the fresh one
    try:
        exec(compile(source, str(path), "exec"), fresh.__dict__)
    finally:
        sys.modules[module_name] = saved
    swap = Swap(str(path))
    try:
        for name, v in fresh.__dict__.items():
            o = module.__dict__.get(name, _MISSING)
            if isinstance(v, types.FunctionType) and isinstance(o, types.FunctionType):
                swap.function(o, v)
            elif isinstance(v, type) and isinstance(o, type) and o.__module__ == module_name:
                swap.klass(o, v)
            elif isinstance(v, SIMPLE) and (o is _MISSING or isinstance(o, SIMPLE)) and not name.startswith("__"):
                swap.item(module.__dict__, name, v)
    except Exception:
        undo(swap)
        raise
    return swap


def undo(swap: Swap) -> None:
    for obj, name, old in reversed(swap.log):
        if isinstance(obj, dict):
            if old is _MISSING:
                obj.pop(name, None)
            else:
                obj[name] = old
        elif old is _MISSING:
            delattr(obj, name)
        else:
            setattr(obj, name, old)
    swap.log.clear()
