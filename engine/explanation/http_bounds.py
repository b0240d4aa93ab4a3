"""Bounds on one HTTP exchange with an LLM service: a wall-clock deadline and a size cap.

Why (issue 12): the SDKs' timeouts bound each socket read, not the request, so a server that
sends one byte every 5 s held a request for 198 s and an endless chunked reply for 146 s; a
1.8 KB gzip bomb (`Content-Encoding: gzip, gzip`) decoded to 1 GB. Both SDKs take an HTTP
transport through public options (openai's `http_client`, google-genai's
`HttpOptions.client_args`), so this module provides one transport that asks for no encoding,
decodes gzip/deflate itself with a bounded decompressor, stops reading at `MAX_REPLY_BYTES`
and raises once the deadline has passed. The caller also waits for the request with its own
clock (`engine.explanation.llm`), so a cancel or the deadline never waits for a socket.
"""

from __future__ import annotations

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
        """The response body through `bounded_chunks`."""

        def __init__(self, inner: Any, decoders: list[Any]) -> None:
            self._inner = inner
            self._decoders = decoders

        def __iter__(self) -> Iterator[bytes]:
            yield from bounded_chunks(
                iter(self._inner), self._decoders, deadline=deadline, max_bytes=max_bytes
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
            response = self._transport_for(request.url).handle_request(request)
            try:
                decoders = _decoders(response.headers.get("content-encoding", ""))
            except UnreadableEncoding:
                response.close()
                raise
            headers = [
                (key, value)
                for key, value in response.headers.raw
                if not decoders or key.lower() not in (b"content-encoding", b"content-length")
            ]
            return httpx2.Response(
                response.status_code,
                headers=headers,
                stream=BoundedStream(response.stream, decoders),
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
    if not proxies or urllib.request.proxy_bypass_environment(host, proxies):
        return None
    return proxies.get(scheme) or proxies.get("all")


def bound_reason(error: BaseException) -> BaseException | None:
    """The bound (`ReplyTooLarge`, `DeadlinePassed`, `UnreadableEncoding`) behind `error`, if
    an SDK wrapped one of ours in its own exception (walks `__cause__` and `__context__`)."""
    seen: set[int] = set()
    current: BaseException | None = error
    while current is not None and id(current) not in seen:
        if isinstance(current, (ReplyTooLarge, DeadlinePassed, UnreadableEncoding)):
            return current
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return None
