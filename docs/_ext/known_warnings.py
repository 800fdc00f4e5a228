"""Warnings the documentation build lets through, each named, with the reason it must wait.

``sphinx-build -W`` turns every warning into an error.  A few come from docstrings that cannot be
fixed yet without changing something else, e.g. a module whose source text keys a shipped cache in
``data/`` (editing even a docstring there makes the cache stale, and only a data regeneration may
refresh it).  ``conf.py`` lists each in ``known_warnings`` as ``(where, message, why)``: the warning
located in ``where`` itself (``docstring of rdkbook.risk.trials``, not of a function in it) whose
message starts with ``message`` is dropped before Sphinx counts it; any other warning still fails the
build.

Which entries were met is written to ``<doctrees>/known-warnings.json``; ``tests/test_docs.py``
checks that every entry is still met, so an entry is removed as soon as its docstring is fixed.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from sphinx.util.logging import WarningSuppressor


class KnownWarnings(logging.Filter):
    """Drops the listed warnings (and remembers which it met)."""

    def __init__(self, app) -> None:
        super().__init__()
        self.app = app
        self.met: set[int] = set()

    def filter(self, record: logging.LogRecord) -> bool:
        location = getattr(record, "location", None)
        if record.levelno < logging.WARNING or not isinstance(location, str):
            return True
        message = record.getMessage()
        for i, (where, start, _why) in enumerate(self.app.config.known_warnings):
            if (location.endswith(where) or f"{where}:" in location) and message.startswith(start):
                self.met.add(i)
                return False
        return True


def _write_met(app, exception) -> None:
    if exception is None:
        known = [list(entry) for entry in app.config.known_warnings]
        met = [known[i] for i in sorted(app._known_warnings.met)]
        Path(app.doctreedir, "known-warnings.json").write_text(json.dumps({"known": known, "met": met}, indent=1))


def setup(app):
    app.add_config_value("known_warnings", (), "env", types=(tuple, list))
    app._known_warnings = KnownWarnings(app)
    for handler in logging.getLogger("sphinx").handlers:
        if any(isinstance(f, WarningSuppressor) for f in handler.filters):
            handler.filters.insert(0, app._known_warnings)  # before the warning is counted (or raised, -W)
    app.connect("build-finished", _write_met)
    return {"parallel_read_safe": False, "parallel_write_safe": True}
