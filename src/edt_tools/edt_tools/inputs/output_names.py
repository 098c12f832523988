"""Names that come from input (a scenario's name) made safe as one path component."""

import re

MAX_COMPONENT_CHARS = 100
UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_component(name: str) -> str:
    """``name`` as a single path component: runs of other characters than letters, digits, ``.``,
    ``_`` and ``-`` become ``_``, leading dots are dropped, at most :data:`MAX_COMPONENT_CHARS`."""
    text = UNSAFE.sub("_", name).lstrip(".")[:MAX_COMPONENT_CHARS]
    return text or "unnamed"
