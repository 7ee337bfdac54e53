"""The studio's local web server: the page, its scripts, and the JSON API over a session.

Bound to 127.0.0.1 only, on a free port unless one is given, with a random
token in the URL (as Jupyter does): a request without it, or addressed to
another host name (a DNS-rebinding page), is refused with 403. Every file the
page loads is served from the installed packages (the page's own files from
``aodi/studio/static``, uPlot's bundle among them in ``static/vendor``), so the
studio works offline. Built on the standard library's
:class:`http.server.ThreadingHTTPServer`: one user on one machine, one thread
a request.

The API (``POST``, JSON bodies; the token in the ``X-Aodi-Token`` header):

* ``/api/evaluate``: a document -> every verdict, curve and response;
* ``/api/slow``: a document -> the largest stable sample time and a delayed loop's
  Theorem 3 bound (the slow verdicts, asked after the others are drawn);
* ``/api/certify``: ``{document, uncertain}`` -> the certified robust stability margin
  over the box (:mod:`aodi.robust`);
* ``/api/campaign``: ``{document, uncertain, samples}`` -> P(stable) over the box (in the
  background; a newer design stops it);
* ``/api/save``, ``/api/report``, ``/api/export``: a document -> the TOML file,
  ``report.html``, a zip of the exported C;
* ``/api/upload?name=F.csv``: the CSV's bytes -> ``{"ref": "upload:F.csv"}``.

A document that the library refuses gets status 400 and ``{"error": MESSAGE}``,
the message ``aodi analyze`` prints for the same file; the server goes on.
"""

from __future__ import annotations

import json
import secrets
import sys
import threading
import time
import urllib.parse
from collections.abc import Callable
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import AodiError, ConfigError
from .session import StudioSession, document_toml

__all__ = ["MAX_BODY_BYTES", "StudioServer", "serve"]

#: Largest request body accepted (an uploaded CSV).
MAX_BODY_BYTES = 25_000_000
#: The page's own files, served from the package.
STATIC = ("index.html", "studio.js", "studio.css", "plots.js", "vendor/uPlot.iife.js",
          "vendor/uPlot.min.css")  # fmt: skip
_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
          ".css": "text/css; charset=utf-8"}  # fmt: skip


def _static(name: str) -> bytes:
    return resources.files("aodi.studio").joinpath("static", *name.split("/")).read_bytes()


class StudioServer:
    """A running studio: ``start()``, the :attr:`url` to open, ``stop()``.

    Parameters
    ----------
    session : StudioSession
        The designs' state (the starting document, the allowed factory).
    port : int, optional
        The port; 0 (the default) takes a free one.

    Raises
    ------
    ConfigError
        If the port cannot be bound.

    Examples
    --------
    >>> import urllib.request
    >>> server = StudioServer(StudioSession()).start()
    >>> urllib.request.urlopen(server.url).status
    200
    >>> server.stop()
    """

    def __init__(self, session: StudioSession, *, port: int = 0) -> None:
        self.session = session
        self.token = secrets.token_urlsafe(24)
        handler = _handler(self)
        try:
            self._httpd = ThreadingHTTPServer(("127.0.0.1", int(port)), handler)
        except OSError as exc:
            raise ConfigError(
                f"--port {port}: cannot listen on 127.0.0.1: {exc.strerror}"
            ) from None
        self._httpd.daemon_threads = True
        self.port = int(self._httpd.server_address[1])
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        """The page's address, token included."""
        return f"http://127.0.0.1:{self.port}/?token={self.token}"

    def start(self) -> StudioServer:
        """Serve in a background thread (for tests and notebooks); returns self."""
        self._thread = threading.Thread(target=self._httpd.serve_forever, daemon=True)
        self._thread.start()
        return self

    def serve_forever(self, *, ready: Callable[[], None] | None = None) -> None:
        """Serve in this thread until Ctrl-C, then stop cleanly.

        Parameters
        ----------
        ready : callable, optional
            Called first (to print the URL, open a browser), under the same Ctrl-C
            guard: an interrupt as soon as the URL is out stops the studio cleanly too.
        """
        try:
            if ready is not None:
                ready()
            self._httpd.serve_forever()
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self) -> None:
        """Release the port and the uploads (after serving, or instead of it)."""
        self._httpd.server_close()
        self.session.close()

    def stop(self) -> None:
        """Stop serving and release the port and the uploads."""
        self._httpd.shutdown()
        self._httpd.server_close()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self.session.close()

    # -- the API ----------------------------------------------------------------------------

    def api(self, path: str, query: dict[str, str], body: bytes) -> tuple[int, str, bytes, str]:
        """Answer one API request: ``(status, content type, body, file name or "")``."""
        s = self.session
        if path == "/api/upload":
            ref = s.save_upload(query.get("name", "data.csv"), body)
            return _json({"ref": ref})
        try:
            document = json.loads(body.decode("utf-8") or "null")
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ConfigError(f"the request is not JSON: {exc}") from None
        if path == "/api/evaluate":
            t0 = time.perf_counter()
            ev = s.evaluate(document)
            out = {"result": ev.payload, "seconds": time.perf_counter() - t0}
            return _json(out)
        if path == "/api/slow":
            return _json(s.slow_verdicts(document))
        if path == "/api/campaign":
            if not isinstance(document, dict) or not isinstance(document.get("uncertain"), dict):
                raise ConfigError("uncertain: give the box as {NAME: {target, uniform}}")
            return _json(s.quick_campaign(document.get("document") or {}, document["uncertain"],
                                          document.get("samples", 200)))  # fmt: skip
        if path == "/api/certify":
            if not isinstance(document, dict) or not isinstance(document.get("uncertain"), dict):
                raise ConfigError("uncertain: give the box as {NAME: {target, uniform}}")
            return _json(s.certify_box(document.get("document") or {}, document["uncertain"]))
        if path == "/api/save":
            s.resolve(document)  # only a valid design is saved
            text = document_toml(document).encode()
            return 200, "application/toml; charset=utf-8", text, "design.toml"
        if path == "/api/report":
            return 200, "text/html; charset=utf-8", s.report_html(document), "report.html"
        if path == "/api/export":
            return 200, "application/zip", s.export_zip(document), "aodi_ctrl.zip"
        return _json({"error": f"no such API: {path}"}, HTTPStatus.NOT_FOUND)


def _json(obj: Any, status: int = HTTPStatus.OK) -> tuple[int, str, bytes, str]:
    return int(status), "application/json", json.dumps(obj, allow_nan=False).encode(), ""


class _Handler(BaseHTTPRequestHandler):
    """One request to a studio (the class a server gets binds :attr:`studio`)."""

    studio: StudioServer
    server_version = "aodi-studio"

    def log_message(self, format: str, *args: Any) -> None:
        pass  # quiet: the terminal shows the URL and errors only

    def _send(self, status: int, ctype: str, body: bytes, filename: str = "") -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        if filename:
            self.send_header("Content-Disposition", f'attachment; filename="{filename}"')
        self.end_headers()
        self.wfile.write(body)

    def _refuse(self, why: str) -> None:
        self._send(HTTPStatus.FORBIDDEN, "text/plain; charset=utf-8", why.encode())

    def _allowed(self, query: dict[str, str]) -> bool:
        host = (self.headers.get("Host") or "").lower()
        if host not in (f"127.0.0.1:{self.studio.port}", f"localhost:{self.studio.port}"):
            self._refuse("aodi studio answers only requests to 127.0.0.1")
            return False
        given = self.headers.get("X-Aodi-Token") or query.get("token", "")
        if not secrets.compare_digest(given.encode(), self.studio.token.encode()):
            self._refuse("aodi studio: missing or wrong token; open the URL it printed")
            return False
        return True

    def _route(self) -> tuple[str, dict[str, str]]:
        parts = urllib.parse.urlsplit(self.path)
        query = dict(urllib.parse.parse_qsl(parts.query))
        return parts.path, query

    def do_GET(self) -> None:
        path, query = self._route()
        if not self._allowed(query):
            return
        if path in ("/", "/index.html"):
            page = _static("index.html").decode().replace("{{TOKEN}}", self.studio.token)
            self._send(HTTPStatus.OK, _TYPES[".html"], page.encode())
        elif path.startswith("/static/") and path.removeprefix("/static/") in STATIC:
            name = path.removeprefix("/static/")
            self._send(HTTPStatus.OK, _TYPES[Path(name).suffix], _static(name))
        elif path == "/api/document":
            s = self.studio.session
            body = {"document": s.document, "source": s.source, "factory": s.factory,
                    "uncertain": s.uncertain}  # fmt: skip
            self._send(*_json(body))
        else:
            self._send(HTTPStatus.NOT_FOUND, "text/plain; charset=utf-8", b"not found")

    def do_POST(self) -> None:
        path, query = self._route()
        if not self._allowed(query):
            return
        try:
            size = int(self.headers.get("Content-Length") or 0)
        except ValueError:
            size = -1
        if not 0 <= size <= MAX_BODY_BYTES:
            self._send(*_json({"error": "the request body is too large or malformed"},
                              HTTPStatus.REQUEST_ENTITY_TOO_LARGE))  # fmt: skip
            return
        body = self.rfile.read(size)
        try:
            self._send(*self.studio.api(path, query, body))
        except ConnectionError:  # the page went away (closed, reloaded) before the answer
            pass
        except AodiError as exc:
            self._send(*_json({"error": " ".join(str(exc).split())}, HTTPStatus.BAD_REQUEST))
        except Exception as exc:  # never stop the server; say what happened
            message = f"internal error ({type(exc).__name__}: {exc}); please report it"
            print(f"aodi studio: {message}", file=sys.stderr)
            self._send(*_json({"error": message}, HTTPStatus.INTERNAL_SERVER_ERROR))


def _handler(server: StudioServer) -> type[BaseHTTPRequestHandler]:
    """The request handler class bound to *server*."""
    return type("Handler", (_Handler,), {"studio": server})


def serve(
    path: Path | None = None,
    *,
    port: int = 0,
    open_browser: bool = True,
    announce: Callable[[str], None] = print,
) -> None:
    """Start the studio on *path* (Rohrs' example without one) and serve until Ctrl-C.

    Parameters
    ----------
    path : Path, optional
        An analysis TOML file; the only source of a plant factory.
    port : int, optional
        The port (0: a free one).
    open_browser : bool, optional
        Open the page in the default browser.
    announce : callable, optional
        Where the URL is printed.

    Returns
    -------
    None
        When Ctrl-C has stopped the server.

    Raises
    ------
    ConfigError
        For a file that does not analyse, or a port that cannot be bound.
    """
    session = StudioSession() if path is None else StudioSession.from_file(path)
    server = StudioServer(session, port=port)

    def ready() -> None:
        announce(f"aodi studio: {server.url}  (Ctrl-C stops it)")
        if open_browser:
            import webbrowser

            webbrowser.open(server.url)

    server.serve_forever(ready=ready)
    announce("aodi studio: stopped")
