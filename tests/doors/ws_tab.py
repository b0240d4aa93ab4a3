"""A tab at the protocol level: a websocket client speaking textual-serve's page protocol.

Why besides Chromium: a hostile participant is not bound to the page (a script can paste a
megabyte, send a thousand keys a second, open and close a hundred tabs), and a plain client
makes those tests quick; what the app draws is read into the same pyte screen.
"""

from __future__ import annotations

import json
import time

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from tests.doors.terminal import Screen, has_words, wait_until


class WsTab:
    """One open tab on `port`: `send` keys, `wait_for` words, `close`."""

    def __init__(self, port: int, columns: int = 100, lines: int = 30) -> None:
        self.screen = Screen(columns, lines)
        self._connection = connect(
            f"ws://127.0.0.1:{port}/ws?width={columns}&height={lines}",
            origin=f"http://127.0.0.1:{port}",
            max_size=None,
            # Frames are buffered however long the test leaves them unread, so the client
            # always answers the server's heartbeat (a full queue would stop its reading).
            max_queue=None,
            ping_interval=None,
            open_timeout=20,
        )
        self.socket: ClientConnection = self._connection.__enter__()
        self.closed = False

    def pump(self) -> None:
        """Feed every frame that has arrived to the screen."""
        while not self.closed:
            try:
                message = self.socket.recv(timeout=0)
            except TimeoutError:
                return
            except ConnectionClosed:
                self.closed = True
                return
            if isinstance(message, bytes):
                self.screen.feed(message)

    def next_frame(self, timeout: float) -> bool:
        """Wait up to `timeout` seconds for the next frame (fed to the screen); True if one
        came."""
        deadline = time.monotonic() + timeout
        while not self.closed:
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            try:
                message = self.socket.recv(timeout=left)
            except TimeoutError:
                return False
            except ConnectionClosed:
                self.closed = True
                return False
            if isinstance(message, bytes):
                self.screen.feed(message)
                return True
        return False

    def wait_for(self, *words: str, timeout: float = 20.0) -> None:
        """Until every one of `words` is on the screen."""
        wait_until(
            self.pump, lambda: has_words(self.screen, *words), timeout, lambda: self.screen.text
        )

    def send(self, keys: str) -> None:
        """Keys as the page sends them (one `stdin` message)."""
        self.socket.send(json.dumps(["stdin", keys]))

    def close(self) -> None:
        """Close the tab's websocket."""
        self._connection.__exit__(None, None, None)
        self.closed = True
