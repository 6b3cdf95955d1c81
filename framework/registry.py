"""Names to plugin classes, for the kinds ``model``, ``path``, ``trajectory``, ``objective``, ``solver``.

Every plugin, built-in or third-party, registers with the :func:`register`
decorator when the module that defines it is imported, and every package,
motionpred's own included (its entry point ``builtin`` names
``motionpred.plugins``), makes that happen through the entry-point group
``motionpred.plugins``. Each entry point names a module, imported for its
registrations, or a callable, called with no argument. Either may contribute
a folder of config files laid out like ``conf/`` (``solver/<name>.yaml``, ...)
that is added to Hydra's search path (:mod:`motionpred.framework.config.plugin_configs`): the
callable returns it (a path, or ``"pkg://package.folder"``), a module sets it
as ``CONFIG_DIR``; ``None`` contributes none.
"""

from __future__ import annotations

import importlib
import importlib.util
from functools import lru_cache
from importlib.metadata import entry_points, packages_distributions
from pathlib import Path
from typing import Any, Callable, Mapping, TypeVar

from motionpred.framework.errors import UserError
from motionpred.framework.plugin_fields import check_fields
from motionpred.framework.plugin_targets import TARGET, target_class

KINDS: tuple[str, ...] = ("model", "path", "trajectory", "objective", "solver")
ENTRY_POINT_GROUP = "motionpred.plugins"

T = TypeVar("T", bound=type)


class Registry:
    """A table of plugin classes by kind and name.

    Each entry remembers the module of its class, so that a duplicate name can
    be reported with both packages (the installed distributions the modules
    come from).
    """

    def __init__(self) -> None:
        self._classes: dict[str, dict[str, type[Any]]] = {kind: {} for kind in KINDS}
        #: Names registered by :meth:`add_lazy`, by kind: the module that registers each when imported.
        self._lazy: dict[str, dict[str, str]] = {kind: {} for kind in KINDS}

    def add(self, kind: str, name: str, cls: type[Any]) -> None:
        """Register ``cls`` under ``kind``/``name``; a name taken by another class is a :class:`UserError`."""
        if kind not in self._classes:
            raise ValueError(f"unknown plugin kind {kind!r}; known kinds: {', '.join(KINDS)}")
        taken = self._classes[kind].get(name)
        lazy = self._lazy[kind].get(name)
        if lazy is not None and lazy != cls.__module__:
            raise UserError(
                f"duplicate {kind} plugin name {name!r}: registered by {lazy} and again by {describe_origin(cls)}; "
                f"uninstall one of the packages or rename one plugin"
            )
        if taken is not None and taken is not cls:
            raise UserError(
                f"duplicate {kind} plugin name {name!r}: registered by {describe_origin(taken)} and again by "
                f"{describe_origin(cls)}; uninstall one of the packages or rename one plugin"
            )
        self._classes[kind][name] = cls
        cls.plugin_name = name

    def get(self, kind: str, name: str) -> type[Any]:
        """The class registered as ``kind``/``name``; an unknown name lists the known ones."""
        load_plugins()
        module = self._lazy.get(kind, {}).get(name)
        if module is not None and name not in self._classes[kind]:
            importlib.import_module(module)
            if name not in self._classes[kind]:
                raise UserError(f"{kind} plugin {name!r}: module {module} was to register it and did not")
        try:
            return self._classes[kind][name]
        except KeyError:
            known = ", ".join(self.names(kind)) if kind in self._classes else "none"
            raise UserError(f"{kind}: unknown plugin {name!r}; known: {known or 'none'}") from None

    def add_lazy(self, kind: str, name: str, module: str) -> None:
        """Register ``kind``/``name`` as provided by ``module``, imported only when the plugin is first asked for.

        For a plugin whose module imports something slow (the URDF model imports torch and
        pytorch-kinematics): runs that do not use it do not pay for the import. The module
        registers the class with :func:`register` as usual.
        """
        if name in self._classes[kind] or self._lazy[kind].get(name, module) != module:
            raise UserError(
                f"duplicate {kind} plugin name {name!r}: registered by "
                f"{self._lazy[kind].get(name) or describe_origin(self._classes[kind][name])} and again "
                f"by {module}; uninstall one of the packages or rename one plugin"
            )
        self._lazy[kind][name] = module

    def names(self, kind: str) -> list[str]:
        """Sorted names registered for ``kind``."""
        load_plugins()
        return sorted(set(self._classes[kind]) | set(self._lazy[kind]))

    def origin(self, kind: str, name: str) -> str:
        """The package (installed distribution) that registered ``kind``/``name``."""
        return package_of(self.get(kind, name))

    def create(self, kind: str, config: Mapping[str, Any] | None, allow_target: bool = False, **extra: Any) -> Any:
        """Instantiate the plugin named by ``config['name']`` with the other fields as keywords.

        The fields are checked against the class's constructor first
        (:func:`motionpred.framework.plugin_fields.check_fields`). A config with
        ``_target_`` instead of ``name`` is refused unless ``allow_target``
        (the app passes its ``allow_targets`` setting); then it names the class
        (:func:`motionpred.framework.plugin_targets.target_class`).
        """
        if not isinstance(config, Mapping):
            raise UserError(
                f"{kind}: expected a config node with a 'name' field; got {config!r}; "
                f"known: {', '.join(self.names(kind))}"
            )
        fields = dict(config)
        if TARGET in fields:
            if not allow_target:
                raise UserError(
                    f"{kind}: _target_ {fields[TARGET]!r} is refused: configs choose registered plugins "
                    f"by 'name:'; known: {', '.join(self.names(kind))}"
                )
            cls = target_class(kind, fields.pop(TARGET))
            fields.pop("name", None)
        elif "name" in fields:
            cls = self.get(kind, str(fields.pop("name")))
        else:
            raise UserError(f"{kind}: the config has no 'name' field; known: {', '.join(self.names(kind))}")
        prefix = f"{kind}.{cls.plugin_name}" if kind == "objective" else kind
        check_fields(f"{kind}.{cls.plugin_name}", prefix, cls, {**fields, **extra})
        return cls(**fields, **extra)


REGISTRY = Registry()


def register(kind: str, name: str) -> Callable[[T], T]:
    """Class decorator: ``@register("solver", "interior_point")``."""

    def decorate(cls: T) -> T:
        REGISTRY.add(kind, name, cls)
        return cls

    return decorate


_loaded = False
#: (package, folder) of the config folders the entry points contributed, in loading order.
_config_dirs: list[tuple[str, Path]] = []


def load_plugins() -> None:
    """Load every ``motionpred.plugins`` entry point (the built-ins' among them), once.

    Raises
    ------
    UserError
        When an entry point fails to load (naming it and its package), gives a
        config folder that does not exist, or registers a name already taken.
    """
    global _loaded
    if _loaded:
        return
    _loaded = True
    for entry in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda entry: (_distribution(entry), entry.name)):
        where = f"entry point {entry.name!r} ({entry.value}) of package {_distribution(entry)}"
        try:
            loaded = entry.load()
            folder = loaded() if callable(loaded) else getattr(loaded, "CONFIG_DIR", None)
        except UserError:
            raise
        except Exception as error:
            raise UserError(f"plugin {where} failed to load: {type(error).__name__}: {error}") from error
        if folder is not None:
            _config_dirs.append((_distribution(entry), _config_folder(where, folder)))


def plugin_config_dirs() -> list[tuple[str, Path]]:
    """The config folders third-party packages contribute, as (package, folder), after loading the plugins."""
    load_plugins()
    return list(_config_dirs)


def package_of(cls: type) -> str:
    """The installed distribution that provides ``cls``'s module (its top-level module name if none)."""
    top = cls.__module__.split(".")[0]
    return ", ".join(sorted(set(_module_distributions().get(top, [top]))))


def describe_origin(cls: type) -> str:
    """``package (module.Class)``, for messages."""
    return f"{package_of(cls)} ({cls.__module__}.{cls.__qualname__})"


@lru_cache(maxsize=1)
def _module_distributions() -> Mapping[str, list[str]]:
    return packages_distributions()


def _distribution(entry: Any) -> str:
    return entry.dist.name if entry.dist is not None else entry.module.split(".")[0]


def _config_folder(where: str, folder: Any) -> Path:
    """A config folder given as a path or as ``pkg://package.folder`` (Hydra's notation), checked to exist."""
    text = str(folder)
    if text.startswith("pkg://"):
        package = text[len("pkg://") :]
        try:
            spec = importlib.util.find_spec(package)
        except ModuleNotFoundError:
            spec = None
        if spec is None or not spec.submodule_search_locations:
            raise UserError(f"plugin {where}: config folder {text!r}: no package {package!r}")
        path = Path(list(spec.submodule_search_locations)[0])
    else:
        path = Path(text).expanduser()
    if not path.is_dir():
        raise UserError(f"plugin {where}: config folder {text!r} does not exist")
    return path.resolve()
