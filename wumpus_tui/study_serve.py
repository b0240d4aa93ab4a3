"""`wumpus-tui study serve DIR`: the study's door in a web browser, served by textual-serve.

Each open tab runs `wumpus-tui study join DIR` in its own process (textual-serve's
`AppService`: the app's web driver speaks to the page over a websocket), so the code screen is
the login and a tab reaches exactly what the terminal door reaches. Why textual-serve and not
a server of our own: the terminal emulation in the page (xterm.js) and the app's web driver
are Textualize's, kept and tested by them; this module only configures them for a study:

- the page is ours (`serve_assets/page.html`): no web font from a public font service (the
  font ships with textual-serve and is served from here), a Content-Security-Policy that lets
  the page load nothing from elsewhere, text sized to the window, the terminal focused on load
  so keys work without a click;
- only the files in `STATIC_FILES` are served (no folder listing, no download route, nothing
  from the study folder); no cookie is ever set;
- past `max_participants` open tabs a new tab gets a plain busy page and starts no process;
- the app is started without a shell and ended with its tab or the server
  (`serve_process.py`), and one process is kept warm so a new tab shows the code screen at
  once.
"""

from __future__ import annotations

import asyncio
import contextlib
import html
import ipaddress
import logging
import sys
from pathlib import Path

import textual_serve
from aiohttp import WSMsgType, web
from textual_serve.app_service import AppService
from textual_serve.server import Server, to_int

from wumpus_tui.serve_process import Spare, StudyAppService, join_argv

log = logging.getLogger("wumpus_tui.study_serve")

ASSETS_DIR = Path(__file__).resolve().parent / "serve_assets"
"""Our page, the busy page, and the page's script and style."""
TEXTUAL_SERVE_STATIC = Path(textual_serve.__file__).resolve().parent / "static"
"""textual-serve's own assets: xterm.js with its driver, its stylesheet, the Roboto Mono font."""

STATIC_FILES: dict[str, tuple[Path, str]] = {
    "js/textual.js": (TEXTUAL_SERVE_STATIC / "js/textual.js", "text/javascript"),
    "css/xterm.css": (TEXTUAL_SERVE_STATIC / "css/xterm.css", "text/css"),
    "fonts/RobotoMono.ttf": (
        TEXTUAL_SERVE_STATIC / "fonts/RobotoMono-VariableFont_wght.ttf",
        "font/ttf",
    ),
    "door.js": (ASSETS_DIR / "door.js", "text/javascript"),
    "door.css": (ASSETS_DIR / "door.css", "text/css"),
}
"""Every file the server hands out, by the name in its URL (`/static/NAME`); nothing else."""

CONTENT_SECURITY_POLICY = (
    "default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
    "font-src 'self'; img-src 'self' data: blob:; connect-src 'self'; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)
"""The page loads only from this server (xterm.js adds inline style elements, hence
'unsafe-inline' for styles only; `connect-src 'self'` covers the page's own websocket)."""

SECURITY_HEADERS = {
    "Content-Security-Policy": CONTENT_SECURITY_POLICY,
    "Cache-Control": "no-store",
    "Referrer-Policy": "no-referrer",
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
}
"""Sent with every answer (a participant's page is never cached, framed or sniffed)."""

MAX_STDIN_MESSAGE = 64 * 1024
"""Longer keyboard input in one message (a huge paste) is dropped whole: no code, consent or
interview answer needs it, and the app never has to digest a megabyte in one event."""
MAX_WEBSOCKET_MESSAGE = 2 * 1024 * 1024
"""aiohttp closes a websocket that sends more than this in one message (bounded memory)."""
BUSY_RETRY_SECONDS = 60


def is_loopback(host: str) -> bool:
    """True for a host name or address that only this machine can reach."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def host_warning(host: str) -> str | None:
    """What the server says when `host` is reachable from other machines (None: loopback)."""
    if is_loopback(host):
        return None
    return (
        f"Warning: serving on {host}, reachable from other machines, over plain HTTP: "
        "codes and answers cross the network unencrypted. Put a reverse proxy with TLS "
        "in front (see the README) or serve on 127.0.0.1."
    )


def _page(name: str, **values: str) -> str:
    """An HTML file of `ASSETS_DIR` with `{{NAME}}` filled in by escaped values."""
    text = (ASSETS_DIR / name).read_text(encoding="utf-8")
    for key, value in values.items():
        text = text.replace("{{" + key + "}}", html.escape(value, quote=True))
    return text


@web.middleware
async def security_headers(request: web.Request, handler: object) -> web.StreamResponse:
    """Every answer, errors included, carries `SECURITY_HEADERS` and never a cookie."""
    try:
        response = await handler(request)  # type: ignore[operator]
    except web.HTTPException as error:
        response = error
    for key, value in SECURITY_HEADERS.items():
        response.headers.setdefault(key, value)
    response.headers.popall("Set-Cookie", None)
    if isinstance(response, web.HTTPException):
        raise response
    return response


class StudyServer(Server):
    """textual-serve's `Server` with the study's page, routes, cap and process handling."""

    def __init__(self, folder: Path, title: str, host: str, port: int, max_participants: int):
        super().__init__(" ".join(join_argv(folder)), host=host, port=port, title=title)
        self.folder = folder
        self.max_participants = max_participants
        self.services: set[StudyAppService] = set()
        self.spare = Spare(join_argv(folder), self.download_manager)

    def initialize_logging(self) -> None:
        """One plain line per event on stderr (never what a participant types)."""
        logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")

    async def _make_app(self) -> web.Application:
        """The routes: the page, its websocket, the listed static files; nothing else."""
        app = web.Application(middlewares=[security_headers])
        app.add_routes(
            [
                web.get("/", self.handle_index, name="index"),
                web.get("/ws", self.handle_websocket, name="websocket"),
                web.get("/static/{name:.+}", self.handle_static, name="static"),
                web.get("/favicon.ico", self.handle_favicon),
            ]
        )
        app.on_startup.append(self.on_startup)
        app.on_shutdown.append(self.on_shutdown)
        return app

    @property
    def full(self) -> bool:
        """True when every place is taken."""
        return len(self.services) >= self.max_participants

    def busy_response(self) -> web.Response:
        """The plain busy page: no process is started."""
        return web.Response(
            status=503,
            text=_page("busy.html", title=self.title),
            content_type="text/html",
            headers={"Retry-After": str(BUSY_RETRY_SECONDS)},
        )

    async def handle_index(self, request: web.Request) -> web.Response:  # type: ignore[override]
        """The study's page, or the busy page when every place is taken."""
        if self.full:
            log.info("busy page (%d open)", len(self.services))
            return self.busy_response()
        font_size = str(max(0, min(to_int(request.query.get("fontsize", "0"), 0), 64)))
        return web.Response(
            text=_page("page.html", title=self.title, font_size=font_size),
            content_type="text/html",
        )

    async def handle_static(self, request: web.Request) -> web.StreamResponse:
        """One of `STATIC_FILES`, by its exact name; any other path is refused."""
        entry = STATIC_FILES.get(request.match_info["name"])
        if entry is None:
            raise web.HTTPNotFound(text="Not found.")
        path, content_type = entry
        return web.Response(body=path.read_bytes(), content_type=content_type)

    async def handle_favicon(self, request: web.Request) -> web.Response:
        """No icon (an empty answer, not an error in the browser's console)."""
        return web.Response(status=204)

    def _same_origin(self, request: web.Request) -> bool:
        """A websocket from this server's own page (a browser always sends Origin)."""
        origin = request.headers.get("Origin")
        if origin is None:
            return True
        host = request.headers.get("Host", "")
        return origin.split("://", 1)[-1].rstrip("/") == host

    async def handle_websocket(self, request: web.Request) -> web.StreamResponse:  # type: ignore[override]
        """One tab: start its `study join`, pass keys and sizes, end the process with the tab."""
        if not self._same_origin(request):
            raise web.HTTPForbidden(text="Not from this server's page.")
        if self.full:
            return self.busy_response()
        websocket = web.WebSocketResponse(heartbeat=15, max_msg_size=MAX_WEBSOCKET_MESSAGE)
        width = max(1, min(to_int(request.query.get("width", "80"), 80), 500))
        height = max(1, min(to_int(request.query.get("height", "24"), 24), 200))
        warm = self.spare.take()
        service = warm or StudyAppService(
            join_argv(self.folder),
            write_bytes=websocket.send_bytes,
            write_str=websocket.send_str,
            close=websocket.close,
            download_manager=self.download_manager,
        )
        self.services.add(service)
        try:
            await websocket.prepare(request)
            if warm is not None:
                await warm.attach(
                    websocket.send_bytes, websocket.send_str, websocket.close, width, height
                )
            else:
                await service.start(width, height)
            log.info("tab opened (process %s; %d open)", service.pid, len(self.services))
            await self._process_messages(websocket, service)
        except (asyncio.CancelledError, ConnectionError):
            pass
        finally:
            await service.stop()
            self.services.discard(service)
            log.info("tab closed (process %s; %d open)", service.pid, len(self.services))
            with contextlib.suppress(Exception):
                await websocket.close()
        return websocket

    async def _process_messages(
        self, websocket: web.WebSocketResponse, app_service: AppService
    ) -> None:  # type: ignore[override]
        """The page's messages: keys (a message over `MAX_STDIN_MESSAGE` dropped), the size,
        ping, focus and blur; anything malformed is ignored."""
        async for message in websocket:
            if message.type != WSMsgType.TEXT:
                continue
            try:
                envelope = message.json()
                kind, data = envelope[0], envelope[1] if len(envelope) > 1 else None
            except (ValueError, TypeError, IndexError, KeyError):
                continue
            if kind == "stdin" and isinstance(data, str):
                if len(data) > MAX_STDIN_MESSAGE:
                    log.info("dropped %d characters of input in one message", len(data))
                    continue
                await app_service.send_bytes(data.encode("utf-8", "replace"))
            elif kind == "resize" and isinstance(data, dict):
                width = max(1, min(to_int(str(data.get("width", 80)), 80), 500))
                height = max(1, min(to_int(str(data.get("height", 24)), 24), 200))
                await app_service.set_terminal_size(width, height)
            elif kind == "ping" and isinstance(data, str):
                await websocket.send_json(["pong", data[:32]])
            elif kind == "blur":
                await app_service.blur()
            elif kind == "focus":
                await app_service.focus()

    async def on_startup(self, app: web.Application) -> None:
        """Say where the study is served (no banner)."""
        print(f"Serving the study {self.title!r} on {self.public_url}", file=sys.stderr)
        print("Press Ctrl+C to stop.", file=sys.stderr, flush=True)
        self.spare.refill()

    async def on_shutdown(self, app: web.Application) -> None:
        """End every tab's process before the server goes (no process outlives it)."""
        await asyncio.gather(
            self.spare.close(), *(service.stop() for service in list(self.services))
        )


def run_serve(folder: Path, host: str, port: int, max_participants: int) -> int:
    """Serve the study in `folder` until Ctrl+C or SIGTERM; the exit code.

    Raises ValueError for a bad port or cap, and the study's own error for a folder that holds
    no readable study (the CLI prints either as one line).
    """
    if not 0 < port < 65536:
        raise ValueError(f"--port must be between 1 and 65535, not {port}")
    if max_participants < 1:
        raise ValueError(f"--max-participants must be at least 1, not {max_participants}")
    folder = folder.resolve()
    title = _study_title(folder)
    warning = host_warning(host)
    if warning is not None:
        print(warning, file=sys.stderr)
    StudyServer(folder, title, host, port, max_participants).serve()
    return 0


def _study_title(folder: Path) -> str:
    """The study's title from its settings (a folder without a study is refused here)."""
    from engine.study import Study

    return str(Study.open(folder).settings.title)
