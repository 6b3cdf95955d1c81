"""mkdocs hook: leave out of the navigation the pages that ``mkdocs.yml`` lists but ``docs/`` lacks.

The site's navigation names every page in its intended order; a page not written yet would make
``mkdocs build --strict`` fail, so it is dropped from the navigation (with a log line) instead.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

log = logging.getLogger("mkdocs.hooks.existing_pages")


def _existing(entries: list[Any], docs_dir: Path) -> list[Any]:
    kept = []
    for entry in entries:
        title, target = next(iter(entry.items())) if isinstance(entry, dict) else (None, entry)
        if isinstance(target, list):
            target = _existing(target, docs_dir)
        elif not (docs_dir / target).is_file():
            log.info("page %s is listed in the navigation but not in %s: left out", target, docs_dir)
            continue
        kept.append({title: target} if title is not None else target)
    return kept


def on_config(config: Any) -> Any:
    """Filter ``config['nav']`` to the pages that exist under ``docs_dir``."""
    if config["nav"]:
        config["nav"] = _existing(config["nav"], Path(config["docs_dir"]))
    return config
