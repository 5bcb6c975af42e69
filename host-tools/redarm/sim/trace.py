"""Follow the harness's JSON-lines trace file: every event, or the ones a test waits for."""
import json
import time
from pathlib import Path


class TraceReader:
    """Reads a growing trace file; keeps every event seen in self.events."""

    def __init__(self, path):
        self.path = Path(path)
        self._fh = None
        self._partial = ""
        self.events = []

    def poll(self) -> list:
        """New complete events since the last call."""
        if self._fh is None:
            if not self.path.exists():
                return []
            self._fh = open(self.path, "r", encoding="utf-8")
        chunk = self._fh.read()
        if not chunk:
            return []
        text = self._partial + chunk
        lines = text.split("\n")
        self._partial = lines.pop()
        new = [json.loads(line) for line in lines if line.strip()]
        self.events.extend(new)
        return new

    def wait_for(self, predicate, timeout_s=10.0, since=0):
        """The first event (at index >= since) matching predicate, or None after timeout_s."""
        deadline = time.monotonic() + timeout_s
        index = since
        while True:
            self.poll()
            while index < len(self.events):
                if predicate(self.events[index]):
                    return self.events[index]
                index += 1
            if time.monotonic() > deadline:
                return None
            time.sleep(0.01)

    def of_kind(self, kind):
        self.poll()
        return [e for e in self.events if e["kind"] == kind]

    def last_joints(self):
        joints = self.of_kind("joints")
        return joints[-1]["deg"] if joints else None

    def close(self):
        if self._fh:
            self._fh.close()
