"""The coupling algorithms and their one registry, :data:`COUPLINGS`.

The interface is :class:`~.algorithm.Algorithm` (libcosim's ``algorithm``);
:class:`~.fixed_step.FixedStepAlgorithm` holds what the fixed-step couplings
share (the FMI 2.0 initialisation, the multi-rate due schedule, when a
slower instance's outputs reach the others and the observers, the order).
Every other module of this package is one coupling that registers itself
with :func:`register` and is imported here, so a new coupling is one new
module (with its test and its line in docs/SCENARIOS.md) and nothing else.
"""
from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from typing import TypeVar

from gimbal_common.errors import GimbalCosimError

from .algorithm import Algorithm
from .fixed_step import FixedStepAlgorithm, gauss_seidel_order

#: Every coupling algorithm by its scenario name (``algorithm.coupling``), in name order.
COUPLINGS: dict[str, type[Algorithm]] = {}

A = TypeVar("A", bound=type[Algorithm])


def register(name: str) -> Callable[[A], A]:
    """Class decorator: the algorithm is :data:`COUPLINGS` ``[name]`` and its ``name`` is ``name``."""
    def add(cls: A) -> A:
        if COUPLINGS.get(name, cls) is not cls:
            raise GimbalCosimError(f"two coupling algorithms named {name!r}: "
                                   f"{COUPLINGS[name].__qualname__} and {cls.__qualname__}")
        cls.name = name
        COUPLINGS[name] = cls
        return cls
    return add


for _module in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_module.name}")

__all__ = ["COUPLINGS", "register", "Algorithm", "FixedStepAlgorithm", "gauss_seidel_order"]
