"""aodi studio: design an AOD-DI controller in the browser, with exact verdicts as you edit.

``aodi studio [FILE.toml]`` starts :class:`StudioServer` on 127.0.0.1 with a
token in its URL and opens the page; every edit goes to
:meth:`StudioSession.evaluate`, which validates the design as ``aodi analyze``
does and returns the library's verdicts, curves and responses as JSON.
"""

from .server import StudioServer, serve
from .session import StudioSession, document_toml

__all__ = ["StudioServer", "StudioSession", "document_toml", "serve"]
