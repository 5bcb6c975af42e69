"""The bridge with a fake Mega: forwarding, sequence numbers, control and take-over, reconnects."""
import time

import pytest
from bridge_util import make_bridge, wait_for
from wsclient import WsClient

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def test_hello_line_and_reply_with_seq(bridge, mega):
    c = WsClient(bridge.ws_url)
    h = c.hello
    assert (h["proto"], h["version"], h["role"], h["line_max"]) == ("redarm-ws", 1, "control", 96)
    assert h["mega"] == "up" and h["controller"] == h["client"]
    c.send("M115")
    tx = c.expect_control("tx")
    assert tx == {"type": "tx", "client": h["client"], "line": "M115"}
    c.expect_line(lambda l: l.startswith("FIRMWARE_NAME:redarm"))
    c.expect_line(lambda l: l.startswith("ok"))
    assert "M115" in mega.received
    seqs = [s for s, _ in c.lines]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), "seq must rise by one per Mega line"
    c.close()


def test_status_polled_while_clients_connected(bridge, mega):
    c = WsClient(bridge.ws_url)
    c.expect_line(lambda l: l.startswith("@status state:"))
    n0 = mega.realtime.count("?")
    time.sleep(0.5)
    assert mega.realtime.count("?") - n0 >= 3, "about one ? per status_ms (100 ms)"
    c.close()
    time.sleep(0.3)
    n1 = mega.realtime.count("?")
    time.sleep(0.4)
    assert mega.realtime.count("?") == n1, "no polling without clients"


def test_observer_cannot_drive_but_can_stop_and_take_over(bridge, mega):
    a = WsClient(bridge.ws_url)
    b = WsClient(bridge.ws_url)
    assert b.hello["role"] == "observe" and b.hello["controller"] == a.hello["client"]
    a.expect_control("role", clients=2)
    b.send("G0 A10")
    err = b.expect_control("error")
    assert err["code"] == "not_controller" and err["line"] == "G0 A10"
    b.send("!")
    b.expect_control("tx", line="!")
    assert wait_for(lambda: "!" in mega.realtime)
    assert "G0 A10" not in mega.received
    b.control(type="take")
    b.expect_control("role", role="control", controller=b.hello["client"])
    a.expect_control("role", role="observe", controller=b.hello["client"])
    a.send("M17")
    assert a.expect_control("error")["code"] == "not_controller"
    b.send("M17")
    b.expect_control("tx", line="M17")
    a.expect_control("tx", line="M17", client=b.hello["client"])  # observers see what is sent
    b.control(type="release")
    a.expect_control("role", controller=None)
    a.close()
    b.close()


def test_controller_leaving_frees_control_and_reconnect_resumes_seq(bridge, mega):
    a = WsClient(bridge.ws_url)
    b = WsClient(bridge.ws_url)
    a.expect_line(lambda l: l.startswith("@status"))
    last = a.lines[-1][0]
    a.close()
    b.expect_control("role", controller=None, clients=1)
    a2 = WsClient(bridge.ws_url)
    assert a2.hello["role"] == "observe" or a2.hello["controller"] is None or a2.hello["controller"] == a2.hello["client"]
    assert a2.hello["seq"] >= last
    assert a2.hello["status"].startswith("@status")
    seq, _ = a2.expect_line(lambda l: True)
    assert seq == a2.hello["seq"] + 1 or seq > a2.hello["seq"]
    a2.close()
    b.close()


def test_client_cap_closes_with_1013(mega):
    from bridge_util import make_bridge, wait_for
    from websockets.exceptions import ConnectionClosed

    br = make_bridge(mega.path, max_clients=2)
    try:
        a, b = WsClient(br.ws_url), WsClient(br.ws_url)
        from websockets.sync.client import connect
        ws = connect(br.ws_url)
        msg = ws.recv(timeout=10)
        assert '"bye"' in msg and '"full"' in msg
        try:
            ws.recv(timeout=10)
            raise AssertionError("expected a close")
        except ConnectionClosed as exc:
            assert exc.rcvd.code == 1013
        a.close()
        assert wait_for(lambda: br.call(lambda: len(br.bridge.hub.clients)) == 1)
        c = WsClient(br.ws_url)  # room again
        c.close()
        b.close()
    finally:
        br.stop()


def test_pin_guards_take_over(mega):
    from bridge_util import make_bridge, wait_for

    br = make_bridge(mega.path, pin="4711")
    try:
        a = WsClient(br.ws_url)
        assert a.hello["pin"] is True and a.hello["role"] == "observe"
        a.control(type="take", pin="0000")
        assert a.expect_control("error")["code"] == "bad_pin"
        a.control(type="take", pin="4711")
        assert a.expect_control("error")["code"] == "bad_pin", "a second try within 1 s is refused"
        time.sleep(1.05)
        a.control(type="take", pin="4711")
        a.expect_control("role", role="control")
        a.close()
    finally:
        br.stop()


def test_app_ping_and_idle_eviction(mega):
    from bridge_util import make_bridge, wait_for
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    br = make_bridge(mega.path, ping_ms=300, timeout_ms=1500)
    try:
        good = WsClient(br.ws_url)
        good.control(type="ping", id="x1")
        assert good.expect_control("pong")["id"] == "x1"
        good.expect_control("ping")
        mute = connect(br.ws_url)  # reads but never answers anything
        codes = []
        t0 = time.monotonic()
        while not codes and time.monotonic() - t0 < 8:
            try:
                mute.recv(timeout=0.05)
            except TimeoutError:
                pass
            except ConnectionClosed as exc:
                codes.append(exc.rcvd.code)
            try:  # the polite client keeps reading, so it answers the bridge's pings
                good._take(good.ws.recv(timeout=0.05))
            except TimeoutError:
                pass
        assert codes == [4000]
        # the polite client answered pings and is still there
        good.control(type="ping", id=2)
        good.expect_control("pong", id=2)
        good.close()
    finally:
        br.stop()


def test_wifi_link_lines_are_sent_and_their_replies_kept_from_clients(mega):
    br = make_bridge(mega.path, wifi_link=True)
    try:
        assert wait_for(lambda: "M2700 S1 C0" in mega.received), mega.received
        c = WsClient(br.ws_url)
        assert wait_for(lambda: "M2700 S2 C1" in mega.received), "at once when a client comes"
        c.send("M115")
        c.expect_line(lambda l: l.startswith("ok"))
        time.sleep(0.3)
        oks = [l for _, l in c.lines if l.startswith("ok") or l.startswith("error:")]
        assert oks == ["ok Q:8"], "one reply: the client's; the M2700 replies were swallowed"
        assert not any(m.get("line", "").startswith("M2700") for m in c.controls if m["type"] == "tx")
        seqs = [s for s, _ in c.lines]
        assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), "no gap for swallowed replies"
        c.close()
    finally:
        br.stop()
