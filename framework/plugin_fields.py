"""A plugin's config fields, read from its constructor, and the checks made before it is built.

A plugin's config node holds ``name`` plus keyword arguments of its class's
``__init__``. :func:`check_fields` turns the mistakes a user can make in such
a node into one-line :class:`~motionpred.framework.errors.UserError` messages that name
the field: an unknown field (a typo), a missing required field, and a value
of the wrong type where the annotation says it simply: ``bool``, ``int``,
``float``, ``str`` (which Python would otherwise accept silently: ``"maybe"``
is a true value, ``8.0`` is not a coefficient count), a sequence (a list) or
a mapping, each optionally ``| None``. What the items of a list or mapping
must be, and every range, is left to the plugin's own checks.
"""

from __future__ import annotations

import inspect
import types
import typing
from collections import abc
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from motionpred.framework.errors import UserError

#: The default of a field that has none.
REQUIRED = inspect.Parameter.empty
_SIMPLE = {
    bool: "true or false",
    int: "an integer",
    float: "a number",
    str: "a string",
    Sequence: "a list",
    Mapping: "a mapping",
}


@dataclass(frozen=True)
class Field:
    """One keyword argument of a plugin's constructor.

    Attributes
    ----------
    name : str
    annotation : str
        The type as written in the signature ("" where there is none).
    default : Any
        The default value, or :data:`REQUIRED`.
    hint : Any
        The resolved type hint (None where it could not be resolved).
    """

    name: str
    annotation: str
    default: Any
    hint: Any

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


def plugin_fields(cls: type) -> tuple[list[Field], bool]:
    """The keyword fields of ``cls(...)`` in signature order, and whether it takes ``**kwargs`` too."""
    try:
        hints = typing.get_type_hints(getattr(cls, "__init__"))
    except Exception:  # an annotation that does not resolve (or a built-in __init__): no type checks
        hints = {}
    fields, open_ended = [], False
    for parameter in inspect.signature(cls).parameters.values():
        if parameter.kind is parameter.VAR_KEYWORD:
            open_ended = True
        elif parameter.kind is not parameter.VAR_POSITIONAL:
            annotation = parameter.annotation
            written = (
                ""
                if annotation is parameter.empty
                else (annotation if isinstance(annotation, str) else inspect.formatannotation(annotation))
            )
            fields.append(Field(parameter.name, written, parameter.default, hints.get(parameter.name)))
    return fields, open_ended


def check_fields(where: str, prefix: str, cls: type, values: Mapping[str, Any]) -> None:
    """Check a plugin's config fields against its constructor before building it.

    Parameters
    ----------
    where : str
        The plugin, for messages about the node (``"solver.interior_point"``).
    prefix : str
        The config path of the node, for messages about one field (``"solver"``,
        ``"objective.discomfort"``).
    cls : type
        The plugin class.
    values : mapping
        The keyword arguments it is about to get.

    Raises
    ------
    UserError
        For an unknown field, a missing required field or a value of the wrong simple type.
    """
    fields, open_ended = plugin_fields(cls)
    names = [field.name for field in fields]
    unknown = [key for key in values if key not in names]
    if unknown and not open_ended:
        raise UserError(
            f"{where}: unknown field(s) {', '.join(map(repr, unknown))}; accepted: {', '.join(names) or 'none'}"
        )
    missing = [field.name for field in fields if field.required and field.name not in values]
    if missing:
        raise UserError(
            f"{where}: required field(s) {', '.join(map(repr, missing))} not set; e.g. {prefix}.{missing[0]}=VALUE"
        )
    for field in fields:
        if field.name in values:
            _check_type(f"{prefix}.{field.name}", field.hint, values[field.name])


def _check_type(path: str, hint: Any, value: Any) -> None:
    simple, optional = _simple_type(hint)
    if simple is None or (optional and value is None):
        return
    if simple is bool:
        ok = isinstance(value, bool)
    elif simple is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif simple is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    elif simple is Sequence:  # a list, tuple or array: anything iterable but text and mappings
        ok = hasattr(value, "__iter__") and not isinstance(value, (str, bytes, abc.Mapping))
    else:
        ok = isinstance(value, simple)
    if not ok:
        raise UserError(f"{path} must be {_SIMPLE[simple]}{' or null' if optional else ''}; got {value!r}")


def _simple_type(hint: Any) -> tuple[Any, bool]:
    """(a key of _SIMPLE, whether None is allowed) for a hint this module checks, else (None, False)."""
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        arguments = typing.get_args(hint)
        others = [arg for arg in arguments if arg is not type(None)]
        if len(others) == 1 and len(arguments) == 2:
            simple, _ = _simple_type(others[0])
            return simple, simple is not None
        return None, False
    origin = typing.get_origin(hint) or hint
    if origin in (list, tuple, abc.Sequence):
        return Sequence, False
    if origin in (dict, abc.Mapping):
        return Mapping, False
    return (hint, False) if hint in _SIMPLE else (None, False)
