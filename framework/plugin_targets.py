"""The class a plugin node's ``_target_`` names (with ``allow_targets=true``), checked against its kind's interface.

Whether a config may use ``_target_`` at all is :mod:`motionpred.framework.config.targets`'s decision; this module
only finds the class, for :meth:`motionpred.framework.registry.Registry.create`.
"""

from __future__ import annotations

import importlib
from typing import Any

from motionpred.framework.errors import UserError

TARGET = "_target_"
#: Plugin kind -> (module, class) of its interface.
INTERFACES = {
    "model": ("motionpred.framework.model", "KinematicModel"),
    "path": ("motionpred.framework.path", "Path"),
    "trajectory": ("motionpred.framework.trajectory", "Trajectory"),
    "objective": ("motionpred.framework.objective", "Objective"),
    "solver": ("motionpred.framework.solver", "Solver"),
}


def target_class(kind: str, target: Any) -> type[Any]:
    """The class a plugin node's ``_target_`` names; it must subclass the kind's interface.

    The class is looked up (its module imported) but nothing is called.
    """
    module_name, interface_name = INTERFACES[kind]
    interface = getattr(importlib.import_module(module_name), interface_name)
    module, _, name = str(target).rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), name) if module else None
    except (ImportError, AttributeError) as error:
        raise UserError(f"{kind}: _target_ {target!r} cannot be found: {error}") from None
    if not (isinstance(cls, type) and issubclass(cls, interface)):
        raise UserError(f"{kind}: _target_ {target!r} is not a subclass of {module_name}.{interface_name}")
    if "plugin_name" not in cls.__dict__:
        setattr(cls, "plugin_name", str(target))
    return cls
