"""Renamed public names: the old spelling keeps working, with a ``DeprecationWarning``."""

from __future__ import annotations

import warnings
from typing import Any


def renamed_keyword(value: Any, old_value: Any, old: str, new: str, where: str) -> Any:
    """The value of a keyword argument renamed from ``old`` to ``new``.

    Args:
        value: the value given as ``new`` (or its default).
        old_value: the value given as ``old``; ``None`` when not given.
        old: the old spelling.
        new: the new spelling.
        where: the function, for the message.

    Returns:
        ``old_value`` (after a ``DeprecationWarning`` naming ``new``) if it was given, else
        ``value``.
    """
    if old_value is None:
        return value
    warnings.warn(f"{where}: the keyword {old}= is deprecated, use {new}=", DeprecationWarning,
                  stacklevel=3)
    return old_value


def renamed_attribute(module: str, name: str, renames: dict[str, tuple[str, Any]]) -> Any:
    """A module ``__getattr__`` body: the value of a renamed module attribute, with a warning.

    Args:
        module: the module's name.
        name: the attribute asked for.
        renames: old name → (new name, value).

    Raises:
        AttributeError: for a name that is not in ``renames``.
    """
    if name in renames:
        new, value = renames[name]
        warnings.warn(f"{module}.{name} is deprecated, use {new}", DeprecationWarning,
                      stacklevel=3)
        return value
    raise AttributeError(f"module {module!r} has no attribute {name!r}")
