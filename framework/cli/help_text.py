"""Plain text for ``--help`` from a module docstring written in reStructuredText.

The command modules document themselves in their docstrings (reStructuredText, as the rest of the
code); a terminal shows that markup literally. :func:`plain_text` drops it: inline literals
````x```` become ``x``, roles such as ``:mod:`a.b``` become ``a.b``, a paragraph ending in ``::``
ends in ``:``, and a ``::`` line of its own goes.
"""

from __future__ import annotations

import re

_ROLE = re.compile(r":[a-z]+:`~?([^`]+)`")
_LITERAL = re.compile(r"``([^`]+)``")


def plain_text(docstring: str) -> str:
    """``docstring`` (reStructuredText) as plain text for a terminal.

    Parameters
    ----------
    docstring : str
        A module docstring.

    Returns
    -------
    str
        The text without roles, inline-literal quotes and literal-block markers, stripped of
        leading and trailing blank lines.
    """
    lines = []
    for line in docstring.strip("\n").splitlines():
        if line.strip() == "::":
            continue
        line = _LITERAL.sub(r"\1", _ROLE.sub(r"\1", line))
        if line.endswith("::"):
            line = line[:-1]
        lines.append(line)
    return "\n".join(lines).strip() + "\n"
