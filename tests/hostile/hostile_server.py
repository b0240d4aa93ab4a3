"""A hostile HTTP server on 127.0.0.1 (issue 12): slow drips, endless chunks, bombs, floods.

Raw sockets, so the attack is exactly what is sent on the wire; every connection is bounded
in time (`MAX_SECONDS`) and the server stops when its block ends.
"""

from __future__ import annotations

import json
import socket
import socketserver
import threading
import time
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

MAX_SECONDS = 30.0
"""No connection is held longer than this, whatever the client does."""


def api_body(api: str, text: str) -> bytes:
    """The JSON body of a successful reply of `api` whose answer is `text`."""
    if api == "gemini":
        body = {"candidates": [{"content": {"role": "model", "parts": [{"text": text}]}}]}
    else:
        body = {
            "id": "x",
            "object": "chat.completion",
            "created": 0,
            "model": "m",
            "choices": [{"index": 0, "message": {"role": "assistant", "content": text}}],
        }
    return json.dumps(body).encode()


def gzip_bomb(decoded: int, layers: int = 2) -> bytes:
    """`decoded` zero bytes, gzipped `layers` times (1 GB is about 1 MB once, 1.8 KB twice)."""
    data = b""
    compressor = zlib.compressobj(9, zlib.DEFLATED, 31)
    block = b"\0" * (1 << 20)
    parts = [compressor.compress(block) for _ in range(decoded // len(block))]
    data = b"".join(parts) + compressor.flush()
    for _ in range(layers - 1):
        outer = zlib.compressobj(9, zlib.DEFLATED, 31)
        data = outer.compress(data) + outer.flush()
    return data


@dataclass
class HostileServer:
    """`mode`: 'drip' (one byte every `interval`), 'chunked' (an endless chunked reply),
    'bomb' (a gzip bomb, `Content-Encoding: gzip, gzip`), 'flood' (a `size`-byte reply),
    'reply' (the API's reply holding `text`), 'short-close' and 'short-hold' (a reply 5,000
    bytes shorter than its Content-Length, then the connection closed, or held open)."""

    mode: str
    api: str = "openai"
    interval: float = 0.2
    size: int = 5 * 1024 * 1024
    text: str = ""
    bomb: bytes = b""
    port: int = 0
    stop: threading.Event = field(default_factory=threading.Event)
    connections: int = 0
    closed_early: int = 0

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def serve(self, conn: socket.socket) -> None:
        self.connections += 1
        conn.settimeout(MAX_SECONDS)
        request = b""
        while b"\r\n\r\n" not in request:
            chunk = conn.recv(65536)
            if not chunk:
                return
            request += chunk
        head, _, body = request.partition(b"\r\n\r\n")
        length = 0
        for line in head.split(b"\r\n"):
            if line.lower().startswith(b"content-length:"):
                length = int(line.split(b":")[1])
        while len(body) < length:
            body += conn.recv(65536)
        started = time.monotonic()

        def send(data: bytes) -> bool:
            if self.stop.is_set() or time.monotonic() - started > MAX_SECONDS:
                return False
            try:
                conn.sendall(data)
            except OSError:
                self.closed_early += 1
                return False
            return True

        ok = b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n"
        if self.mode == "drip":
            payload = api_body(self.api, "x" * 50_000)
            send(ok + f"Content-Length: {len(payload)}\r\n\r\n".encode())
            for byte in payload:
                if not send(bytes([byte])) or self.stop.wait(self.interval):
                    return
        elif self.mode == "chunked":
            send(ok + b"Transfer-Encoding: chunked\r\n\r\n")
            while send(b"400\r\n" + b" " * 1024 + b"\r\n"):
                if self.stop.wait(self.interval):
                    return
        elif self.mode == "bomb":
            send(
                ok
                + b"Content-Encoding: gzip, gzip\r\n"
                + f"Content-Length: {len(self.bomb)}\r\n\r\n".encode()
                + self.bomb
            )
        elif self.mode in ("short-close", "short-hold"):  # a lying Content-Length
            payload = api_body(self.api, "z" * 2000)
            lie = f"Content-Length: {len(payload) + 5000}\r\n\r\n".encode()
            send(ok + lie + payload)
            if self.mode == "short-hold":
                self.stop.wait(MAX_SECONDS)
        elif self.mode == "flood":
            payload = api_body(self.api, "y" * self.size)
            send(ok + f"Content-Length: {len(payload)}\r\n\r\n".encode() + payload)
        else:
            payload = api_body(self.api, self.text)
            send(ok + f"Content-Length: {len(payload)}\r\n\r\n".encode() + payload)


@contextmanager
def hostile(server: HostileServer) -> Iterator[HostileServer]:
    """Run `server` on a free port of 127.0.0.1 until the block ends."""

    class Handler(socketserver.BaseRequestHandler):
        def handle(self) -> None:
            server.serve(self.request)

    tcp = socketserver.ThreadingTCPServer(("127.0.0.1", 0), Handler)
    tcp.daemon_threads = True
    server.port = tcp.server_address[1]
    thread = threading.Thread(target=tcp.serve_forever, kwargs={"poll_interval": 0.05})
    thread.daemon = True
    thread.start()
    try:
        yield server
    finally:
        server.stop.set()
        tcp.shutdown()
        tcp.server_close()
        thread.join(5)
