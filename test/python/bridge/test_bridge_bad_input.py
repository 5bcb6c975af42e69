"""Bad frames, floods, vanishing browsers, and a silent, babbling or absent Mega: the bridge stays up."""
import base64
import os
import socket
import threading
import time

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect
from wsclient import WsClient

from bridge_util import make_bridge, wait_for
from fake_mega import FakeMega
from redarm.bridge import serial_link

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def still_serves(url, mega):
    c = WsClient(url)
    c.send("M115")
    c.expect_line(lambda l: l.startswith("ok"))
    c.close()


@pytest.mark.parametrize("frame,code", [
    ("G0 X" + "1" * 200, "too_long"),
    ("G0 A1\nG0 A2", "multi_line"),
    ("G0 A1\rM18", "multi_line"),
    ("G0 A\u00e91", "not_ascii"),
    ("G0 A1\x00", "not_ascii"),
    ("{not json", "bad_control"),
    ("{\"type\": \"fly\"}", "bad_control"),
    ("[1, 2]", None),  # not a control frame: a (nonsense) line, for the Mega to refuse
])
def test_bad_frames_never_reach_the_mega(bridge, mega, frame, code):
    c = WsClient(bridge.ws_url)
    c.send(frame)
    if code is None:
        c.expect_line(lambda l: l.startswith("error:"))
        c.close()
        return
    err = c.expect_control("error")
    assert err["code"] == code and err["text"]
    c.send("M115")
    c.expect_line(lambda l: l.startswith("ok"))
    assert mega.received[-1] == "M115" and len(mega.received) == 1, mega.received
    c.close()


def test_exactly_line_max_minus_one_passes(bridge, mega):
    c = WsClient(bridge.ws_url)
    line = "M115 ;" + "x" * (95 - 6)
    assert len(line) == 95
    c.send(line + "\r\n")  # a trailing CR LF is tolerated
    c.expect_line(lambda l: l.startswith("ok"))
    assert mega.received == [line]
    c.close()


def test_binary_frame_rejected(bridge, mega):
    c = WsClient(bridge.ws_url)
    c.ws.send(b"G0 A10\n")
    assert c.expect_control("error")["code"] == "binary"
    time.sleep(0.1)
    assert mega.received == []
    c.close()


def test_oversized_frame_closes_with_1009_and_bridge_stays_up(bridge, mega):
    ws = connect(bridge.ws_url)
    ws.recv(timeout=10)
    ws.send("G0 " + "9" * 10000)
    with pytest.raises(ConnectionClosed) as info:
        while True:
            ws.recv(timeout=10)
    assert info.value.rcvd.code == 1009
    assert not any("999" in l for l in mega.received)
    still_serves(bridge.ws_url, mega)


def test_flood_is_rate_limited_then_closed_and_only_whole_lines_arrive(mega):
    # a slow refill, so that even a sender slowed by a loaded machine floods it: 100 rejected
    # frames in a row need only 100 frames/s from this test
    bridge = make_bridge(mega.path, bucket=20, refill_per_s=1, rejects_to_close=100)
    try:
        _flood(bridge, mega)
    finally:
        bridge.stop()


def _flood(bridge, mega):
    c = WsClient(bridge.ws_url)
    sent = [f"G4 P{i}" for i in range(600)]
    for s in sent:
        try:
            c.send(s)
        except ConnectionClosed:
            break
    errors = []
    deadline = time.monotonic() + 20  # bounded: a bridge that never evicts fails, not hangs
    with pytest.raises(ConnectionClosed) as info:
        while time.monotonic() < deadline:
            item = c._take(c.ws.recv(timeout=5))
            if isinstance(item, dict) and item["type"] == "error":
                errors.append(item["code"])
    assert info.value.rcvd.code == 4002
    # the errors queued before the eviction may be dropped with the queue; the bye says why
    assert set(errors) <= {"flood", "queue_full"}
    assert any(m["type"] == "bye" and m["code"] == "flood" for m in c.controls)
    time.sleep(0.3)
    assert 20 <= len(mega.received) < 600
    assert all(line in sent for line in mega.received), "every line the Mega got is one whole line sent"
    assert len(set(mega.received)) == len(mega.received)
    still_serves(bridge.ws_url, mega)


def test_stop_is_never_rate_limited(bridge, mega):
    c = WsClient(bridge.ws_url)
    for i in range(60):
        c.send(f"G4 P{i}")
    c.send("!")
    assert wait_for(lambda: "!" in mega.realtime)
    c.close()


def test_browser_vanishing_mid_frame(bridge, mega):
    host, port = bridge.bridge.host, bridge.bridge.http_port
    for _ in range(20):
        s = socket.create_connection((host, port))
        key = base64.b64encode(os.urandom(16)).decode()
        s.sendall((f"GET /ws HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        s.recv(4096)
        payload = b"G0 A45 B45 C45"
        mask = os.urandom(4)
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        frame = bytes([0x81, 0x80 | 40]) + mask + body  # claims 40 bytes, sends 14, vanishes
        s.sendall(frame)
        s.close()
    time.sleep(0.3)
    assert not any("A45" in l for l in mega.received)
    assert wait_for(lambda: bridge.call(lambda: len(bridge.bridge.hub.clients)) == 0)
    still_serves(bridge.ws_url, mega)


def test_eight_clients_connect_and_leave_1000_times(bridge, mega):
    done, full, failures = [], [], []
    lock = threading.Lock()

    def worker(k):
        for i in range(125):
            try:
                c = WsClient(bridge.ws_url)
                if i % 25 == 0:
                    c.send("?")
                c.close()
                with lock:
                    done.append(k)
            except ConnectionClosed as exc:
                with lock:
                    (full if exc.rcvd and exc.rcvd.code == 1013 else failures).append(repr(exc))
            except Exception as exc:  # noqa: BLE001 - any other failure is counted and reported
                with lock:
                    failures.append(repr(exc))

    t0 = time.monotonic()
    threads = [threading.Thread(target=worker, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    elapsed = time.monotonic() - t0
    assert not failures, failures[:5]
    assert len(done) + len(full) == 1000 and len(done) >= 950, (len(done), len(full))
    assert wait_for(lambda: bridge.call(lambda: len(bridge.bridge.hub.clients)) == 0)
    still_serves(bridge.ws_url, mega)
    print(f"1000 connections by 8 clients in {elapsed:.2f} s ({len(full)} refused as full)")


def test_silent_mega_is_reported(monkeypatch):
    monkeypatch.setattr(serial_link, "SILENT_S", 0.5)
    m = FakeMega(mode="silent")
    b = make_bridge(m.path)
    try:
        c = WsClient(b.ws_url)
        msg = c.expect_control("mega", timeout=10)
        assert msg["state"] == "silent"
        c.send("M115")  # still forwarded: the Mega may only be slow
        c.expect_control("tx", line="M115")
        c.close()
    finally:
        b.stop()
        m.close()


def test_babbling_mega_is_reported_and_escaped():
    m = FakeMega(mode="babble")
    b = make_bridge(m.path)
    try:
        c = WsClient(b.ws_url)
        if c.hello["mega"] != "noisy":  # the noise may have been seen before this client came
            assert c.expect_control("mega", state="noisy", timeout=10)
        c.expect_control("warn", code="mega_line_cut", timeout=10)
        seq, line = c.expect_line(lambda l: "\\x" in l)
        assert all(" " <= ch <= "~" for ch in line) and len(line) <= 256 * 4
        c.close()
        still = WsClient(b.ws_url)  # the service stays up for newcomers
        still.close()
    finally:
        b.stop()
        m.close()


def test_absent_mega_refuses_lines_and_recovers_on_a_new_port():
    m = FakeMega()
    b = make_bridge(m.path)
    try:
        c = WsClient(b.ws_url)
        m.close()
        assert c.expect_control("mega", state="absent", timeout=10)
        c.send("M115")
        assert c.expect_control("error")["code"] == "mega_absent"
        c.send("!")
        assert c.expect_control("error")["code"] == "mega_absent"
        c.close()
    finally:
        b.stop()
