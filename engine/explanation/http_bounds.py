"""Bounds on one HTTP exchange with an LLM service: a wall-clock deadline and a size cap.

Why (issue 12): the SDKs' timeouts bound each socket read, not the request, so a server that
sends one byte every 5 s held a request for 198 s and an endless chunked reply for 146 s; a
1.8 KB gzip bomb (`Content-Encoding: gzip, gzip`) decoded to 1 GB. Both SDKs take an HTTP
transport through public options (openai's `http_client`, google-genai's
`HttpOptions.client_args`), so this module provides one transport that asks for no encoding,
decodes gzip/deflate itself with a bounded decompressor, stops reading at `MAX_REPLY_BYTES`
and raises once the deadline has passed. The caller also waits for the request with its own
clock (`engine.explanation.llm`), so a cancel or the deadline never waits for a socket.

The same transport is where two more rules live, for both SDKs at once: a redirect to another
origin (scheme, host or port) is refused, never followed (Gemini re-sent its key, and OpenAI
its whole prompt, to wherever a 302 or 307 pointed); and a server on this machine (loopback)
is never reached through a proxy the environment names (HTTP_PROXY captured a local Ollama's
requests, key and study data included).
"""

from __future__ import annotations

import ipaddress
import time
import zlib
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import httpx2

MAX_REPLY_BYTES = 256 * 1024
"""Largest reply body read from a service, after decoding (256 KiB; a full explanation is
about 5 KB). A longer reply is refused as too large."""

_WBITS = {"gzip": 31, "x-gzip": 31, "deflate": 15}
"""zlib window settings of the encodings decoded here (gzip header, zlib header)."""


class ReplyTooLarge(Exception):
    """The service's reply body (decoded) is over the size cap."""


class DeadlinePassed(Exception):
    """The request's wall-clock deadline passed while the reply was being read."""


class UnreadableEncoding(Exception):
    """The service sent a content encoding this client did not ask for and cannot bound."""


class RedirectRefused(Exception):
    """The service answered with a redirect to another origin; it was not followed."""

    def __init__(self, status: int, origin: str) -> None:
        super().__init__(status, origin)
        self.status = status
        self.origin = origin
        """The origin redirected to ('http://127.0.0.1:8081'): no path, query or user."""


class ReplyCutShort(Exception):
    """The reply body stopped before the length the service announced (Content-Length)."""

    def __init__(self, announced: int, received: int, *, closed: bool) -> None:
        super().__init__(announced, received, closed)
        self.announced = announced
        self.received = received
        self.closed = closed
        """True: the connection was closed; False: the server stopped sending and waited."""


REDIRECT_STATUSES = (301, 302, 303, 307, 308)

_DEFAULT_PORTS = {"http": 80, "https": 443}


def _origin(url: httpx2.URL) -> tuple[str, str, int | None]:
    """A URL's origin: scheme, host and port (the scheme's default port filled in)."""
    scheme = url.scheme.lower()
    return scheme, url.host.lower(), url.port or _DEFAULT_PORTS.get(scheme)


def refused_redirect(request: httpx2.Request, response: httpx2.Response) -> RedirectRefused | None:
    """A `RedirectRefused` if `response` redirects `request` to another origin, else None
    (a redirect within the same origin may be followed: the key and prompt stay there)."""
    location = response.headers.get("location")
    if response.status_code not in REDIRECT_STATUSES or not location:
        return None
    try:
        target = request.url.join(location)
        scheme, host, port = _origin(target)
    except Exception:  # a Location that is no URL: refused like a foreign one
        return RedirectRefused(response.status_code, "an address that is not a valid URL")
    if (scheme, host, port) == _origin(request.url):
        return None
    shown = f"[{host}]" if ":" in host else host
    return RedirectRefused(response.status_code, f"{scheme}://{shown}:{port}")


def _decoders(header: str) -> list[Any]:
    """zlib decompressors for a `Content-Encoding` header, in decoding order."""
    names = [part.strip().lower() for part in header.split(",") if part.strip()]
    names = [name for name in names if name != "identity"]
    if any(name not in _WBITS for name in names):
        raise UnreadableEncoding(header)
    return [zlib.decompressobj(_WBITS[name]) for name in reversed(names)]


def bounded_chunks(
    chunks: Iterator[bytes], decoders: list[Any], *, deadline: float, max_bytes: int
) -> Iterator[bytes]:
    """The decoded bytes of `chunks`, raising `ReplyTooLarge` past `max_bytes` (every stage of
    decoding is capped, so a bomb never expands in memory) or `DeadlinePassed` after
    `deadline` (a `time.monotonic()` value)."""
    total = 0
    for chunk in chunks:
        if time.monotonic() > deadline:
            raise DeadlinePassed
        data = chunk
        for decoder in decoders:
            data = decoder.decompress(data, max_bytes + 1)
            if decoder.unconsumed_tail or len(data) > max_bytes:
                raise ReplyTooLarge
        total += len(data)
        if total > max_bytes:
            raise ReplyTooLarge
        if data:
            yield data
    tail = b""
    for decoder in decoders:
        tail = decoder.decompress(tail, max_bytes + 1) + decoder.flush()
    if total + len(tail) > max_bytes:
        raise ReplyTooLarge
    if tail:
        yield tail


def bounded_transport(timeout: float, max_bytes: int = MAX_REPLY_BYTES) -> httpx2.BaseTransport:
    """An `httpx2` transport for one request: `timeout` seconds of wall clock from now, at most
    `max_bytes` of decoded body per response, no retries of its own."""
    import httpx2

    deadline = time.monotonic() + timeout

    class BoundedStream(httpx2.SyncByteStream):
        """The response body through `bounded_chunks`; a body that stops short of its
        Content-Length raises `ReplyCutShort` (what happened, not a bare timeout)."""

        def __init__(self, inner: Any, decoders: list[Any], announced: int | None) -> None:
            self._inner = inner
            self._decoders = decoders
            self._announced = announced
            self._received = 0

        def _counted(self) -> Iterator[bytes]:
            try:
                for chunk in self._inner:
                    self._received += len(chunk)
                    yield chunk
            except Exception as error:
                short = self._announced is not None and self._received < self._announced
                if not short:
                    raise
                names = {cls.__name__ for cls in type(error).__mro__}
                closed = not names & {"TimeoutException", "ReadTimeout", "TimeoutError"}
                raise ReplyCutShort(self._announced or 0, self._received, closed=closed) from error

        def __iter__(self) -> Iterator[bytes]:
            yield from bounded_chunks(
                self._counted(), self._decoders, deadline=deadline, max_bytes=max_bytes
            )

        def close(self) -> None:
            self._inner.close()

    class BoundedTransport(httpx2.BaseTransport):
        """Plain HTTP transport plus the bounds above; the proxy the environment names, as
        httpx would use it (a client given a transport stops reading HTTPS_PROXY itself)."""

        def __init__(self) -> None:
            self._inner: dict[str | None, httpx2.HTTPTransport] = {}

        def _transport_for(self, url: httpx2.URL) -> httpx2.HTTPTransport:
            proxy = environment_proxy(url.scheme, url.host)
            if proxy not in self._inner:
                self._inner[proxy] = httpx2.HTTPTransport(retries=0, proxy=proxy)
            return self._inner[proxy]

        def handle_request(self, request: httpx2.Request) -> httpx2.Response:
            if time.monotonic() > deadline:
                raise DeadlinePassed
            request.headers["Accept-Encoding"] = "identity"
            # No socket wait may outlast the deadline either (a server that sends part of its
            # reply and then waits is then told apart from one that never answered).
            left = max(0.01, deadline - time.monotonic())
            limits = dict(request.extensions.get("timeout") or {})
            for name in ("connect", "read", "write", "pool"):
                limits[name] = left if limits.get(name) is None else min(limits[name], left)
            request.extensions["timeout"] = limits
            response = self._transport_for(request.url).handle_request(request)
            refused = refused_redirect(request, response)
            if refused is not None:
                response.close()
                raise refused
            try:
                decoders = _decoders(response.headers.get("content-encoding", ""))
            except UnreadableEncoding:
                response.close()
                raise
            length = response.headers.get("content-length", "")
            announced = int(length) if length.isdigit() and len(length) < 19 else None
            headers = [
                (key, value)
                for key, value in response.headers.raw
                if not decoders or key.lower() not in (b"content-encoding", b"content-length")
            ]
            return httpx2.Response(
                response.status_code,
                headers=headers,
                stream=BoundedStream(response.stream, decoders, announced),
                extensions=response.extensions,
            )

        def close(self) -> None:
            for transport in self._inner.values():
                transport.close()

    return BoundedTransport()


def environment_proxy(scheme: str, host: str) -> str | None:
    """The proxy URL the environment (HTTPS_PROXY, HTTP_PROXY, ALL_PROXY, NO_PROXY) names for
    a request to `host` over `scheme`, or None."""
    import urllib.request

    proxies = urllib.request.getproxies_environment()
    if not proxies or is_loopback(host) or urllib.request.proxy_bypass_environment(host, proxies):
        return None
    return proxies.get(scheme) or proxies.get("all")


def is_loopback(host: str) -> bool:
    """True for this machine's own addresses: `localhost` (and `*.localhost`), 127.0.0.0/8,
    ::1. Such a server is never reached through a proxy (it would see the key and the data)."""
    name = host.strip("[]").rstrip(".").lower()
    if name == "localhost" or name.endswith(".localhost"):
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


def bound_reason(error: BaseException) -> BaseException | None:
    """The bound (`ReplyTooLarge`, `DeadlinePassed`, `UnreadableEncoding`, `RedirectRefused`,
    `ReplyCutShort`) behind `error`, if an SDK wrapped one of ours in its own exception
    (walks `__cause__` and `__context__`)."""
    seen: set[int] = set()
    current: BaseException | None = error
    while current is not None and id(current) not in seen:
        if isinstance(current, _BOUNDS):
            return current
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return None


_BOUNDS = (ReplyTooLarge, DeadlinePassed, UnreadableEncoding, RedirectRefused, ReplyCutShort)
