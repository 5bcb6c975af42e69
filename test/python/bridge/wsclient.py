"""A small synchronous WebSocket client for the bridge tests: frames split into Mega lines and control messages."""
import json
import time

from websockets.sync.client import connect


class WsClient:
    def __init__(self, url: str, timeout: float = 10.0):
        self.ws = connect(url, open_timeout=timeout, close_timeout=2)  # noqa: closed in close()
        self.lines = []  # (seq, line)
        self.controls = []
        self.hello = self.expect(lambda m: m.get("type") == "hello", timeout)

    def _take(self, frame):
        if isinstance(frame, bytes):
            raise AssertionError("the bridge sent a binary frame")
        if frame.startswith("{"):
            msg = json.loads(frame)
            self.controls.append(msg)
            if msg["type"] == "ping":
                self.ws.send(json.dumps({"type": "pong", "id": msg["id"]}))
            return msg
        seq, _, line = frame.partition(" ")
        self.lines.append((int(seq), line))
        return (int(seq), line)

    def expect(self, pred, timeout: float = 10.0):
        """Read until pred(item) holds for a control dict or a (seq, line) tuple; returns it."""
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                raise AssertionError("timed out waiting for a frame")
            item = self._take(self.ws.recv(timeout=left))
            if pred(item):
                return item

    def expect_control(self, type_, timeout=10.0, **fields):
        return self.expect(lambda m: isinstance(m, dict) and m.get("type") == type_
                           and all(m.get(k) == v for k, v in fields.items()), timeout)

    def expect_line(self, pred, timeout=10.0):
        return self.expect(lambda m: isinstance(m, tuple) and pred(m[1]), timeout)

    def send(self, frame):
        self.ws.send(frame)

    def control(self, **msg):
        self.ws.send(json.dumps(msg))

    def close(self):
        self.ws.close()
