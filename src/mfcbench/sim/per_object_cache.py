"""A cache of values derived from immutable objects (plants, references), kept across batches
while the object lives: the batches of a study share them (a sample's plant flies under every
controller, every run flies the same reference)."""

from __future__ import annotations

import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable
from typing import Any


class PerObjectCache:
    """Values derived from immutable objects (plants, references), kept across calls while
    the object lives: the batches of a study share them (a sample's plant flies under every
    controller, every run flies the same reference). Keyed by the object's identity and a
    weak reference to it (an identity reused by a new object is not a hit); at most ``size``
    values, the oldest dropped first. Only a cache: a value is what ``make`` computes."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.lock = threading.Lock()
        self.values: OrderedDict[tuple[Any, ...], tuple[weakref.ref[Any], Any]] = OrderedDict()

    def get(self, obj: Any, extra: tuple[Any, ...], make: Callable[[], Any]) -> Any:
        """The value of ``obj`` (and ``extra``): kept, or made now by ``make``."""
        key = (id(obj), *extra)
        with self.lock:
            hit = self.values.get(key)
        if hit is not None and hit[0]() is obj:
            return hit[1]
        value = make()
        try:
            ref = weakref.ref(obj)
        except TypeError:  # an object without weak references: not kept
            return value
        with self.lock:
            self.values[key] = (ref, value)
            while len(self.values) > self.size:
                self.values.popitem(last=False)
        return value
