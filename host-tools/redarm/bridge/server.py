"""The host bridge: aiohttp serving web-ui and /ws, proxying to a Mega on a serial port or pty."""
import asyncio
import json
import logging
import threading
import time

import aiohttp
from aiohttp import web

from ..paths import PROTOCOL_JSON
from .framing import FRAME_HARD_MAX, control
from .hub import Hub, Policy
from .serial_link import MegaLink
from .static import StaticFiles

# How often a client's handler looks at whether the hub has evicted it (an idle socket gives
# no message to wake it): the eviction's close leaves at most this late.
CLOSE_CHECK_S = 0.1

log = logging.getLogger("redarm.bridge")


def line_max_from_protocol(path=PROTOCOL_JSON, default: int = 96) -> int:
    try:
        return int(json.loads(path.read_text())["line_max"])
    except (OSError, ValueError, KeyError, TypeError):
        return default


class Bridge:
    """One bridge: start() on a running loop, then .url; stop() closes clients and the port."""

    def __init__(self, port: str, host: str = "127.0.0.1", http_port: int = 8080, *,
                 baud: int = 115200, policy: Policy = None, static: StaticFiles = None):
        self.host, self.http_port = host, http_port
        self.policy = policy or Policy(line_max=line_max_from_protocol())
        self.link = MegaLink(port, baud)
        self.hub = Hub(self.policy, self.link)
        self.link.on_line = self.hub.on_mega_line
        self.link.on_state = self.hub.on_mega_state
        self.link.on_cut = self.hub.on_mega_cut
        self.static = static or StaticFiles()
        self.sockets = {}  # client id -> WebSocketResponse
        self.hub.evict_cb = self._evicted
        self.runner = None
        self._tasks = []
        self.url = None

    async def start(self):
        app = web.Application()
        app.router.add_get("/ws", self._ws)
        app.router.add_get("/{tail:.*}", self.static.handle)
        self.runner = web.AppRunner(app, access_log=None, handle_signals=False)
        await self.runner.setup()
        site = web.TCPSite(self.runner, self.host, self.http_port)
        await site.start()
        bound = site._server.sockets[0].getsockname()
        self.http_port = bound[1]
        self.url = f"http://{self.host}:{self.http_port}/"
        await self.link.start()
        self._tasks.append(asyncio.create_task(self._housekeeping()))

    async def stop(self):
        for t in self._tasks:
            t.cancel()
        for cid, ws in list(self.sockets.items()):
            await self._close(ws, 1000, "shutdown", "the bridge is stopping")
        await self.link.stop()
        if self.runner:
            await self.runner.cleanup()

    async def _housekeeping(self):
        ping_every = self.policy.ping_ms / 1000
        next_ping, ping_id = time.monotonic() + ping_every, 0
        next_wifi, wifi_sent = 0.0, None
        step = min(0.05, self.policy.status_ms / 2000)
        while True:
            now = time.monotonic()
            due = now >= next_ping
            if due:
                ping_id += 1
                next_ping = now + ping_every
            self.hub.tick(now, due, ping_id)
            if self.hub.status_poll_due(now):
                self.link.write_realtime("?")
            if self.policy.wifi_link:  # like the D1: every 5 s, and at once when clients change
                line = self.hub.wifi_link_line()
                if (now >= next_wifi or line != wifi_sent) and self.hub.send_own_line(line):
                    next_wifi, wifi_sent = now + 5.0, line
            await asyncio.sleep(step)

    def _evicted(self, client):
        # Nothing to do here: the client's handler sees client.closing within CLOSE_CHECK_S and
        # closes from its own task. A close from another task while the handler waits in
        # receive() makes aiohttp drop the connection at once, and with a flooding client's
        # frames unread the kernel then resets it: the client never sees the close frame.
        pass

    def _start_close(self, ws, code: int, bye: str, text: str):
        # One close per socket, with the first reason decided; later callers wait for it, so
        # the handler never returns first (aiohttp would then close with a plain 1000).
        task = getattr(ws, "_redarm_close_task", None)
        if task is None:
            task = asyncio.get_running_loop().create_task(self._do_close(ws, code, bye, text))
            ws._redarm_close_task = task
        return task

    async def _close(self, ws, code: int, bye: str, text: str):
        await asyncio.shield(self._start_close(ws, code, bye, text))

    async def _do_close(self, ws, code: int, bye: str, text: str):
        try:
            await asyncio.wait_for(ws.send_str(control("bye", code=bye, text=text)), 0.5)
        except (asyncio.TimeoutError, ConnectionError, RuntimeError, aiohttp.ClientError):
            pass
        try:
            await asyncio.wait_for(ws.close(code=code, message=bye.encode()), 1.0)
        except (asyncio.TimeoutError, ConnectionError, RuntimeError):
            pass

    async def _ws(self, request: web.Request):
        ws = web.WebSocketResponse(max_msg_size=FRAME_HARD_MAX, autoping=True, heartbeat=None)
        await ws.prepare(request)
        if self.hub.full():
            await self._close(ws, 1013, "full", f"{self.policy.max_clients} clients already connected")
            return ws
        client = self.hub.add(ws)
        self.sockets[client.id] = ws
        writer = asyncio.create_task(self._write(client, ws))
        try:
            while not client.closing:
                try:
                    msg = await ws.receive(timeout=CLOSE_CHECK_S)
                except asyncio.TimeoutError:
                    continue  # an idle client: look at client.closing again
                if msg.type in (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSING,
                                aiohttp.WSMsgType.CLOSED):
                    break
                if client.closing:
                    break
                if msg.type == aiohttp.WSMsgType.TEXT:
                    self.hub.on_text(client, msg.data)
                elif msg.type == aiohttp.WSMsgType.BINARY:
                    client.last_rx = time.monotonic()
                    self.hub.on_binary(client)
                elif msg.type == aiohttp.WSMsgType.ERROR:
                    break
        finally:
            self.hub.remove(client)
            self.sockets.pop(client.id, None)
            writer.cancel()
            if client.closing and client.closing[1] != "gone":
                await self._close(ws, *client.closing)
            elif ws.close_code is None and not ws.closed:
                await self._close(ws, 1000, "gone", "")
        return ws

    async def _write(self, client, ws):
        try:
            await client.writer()
        except (ConnectionError, RuntimeError, aiohttp.ClientError) as exc:
            log.info("client %d: send failed (%s)", client.id, exc)
            self.hub.evict(client, 1001, "gone", "send failed")


def run(port: str, host: str = "127.0.0.1", http_port: int = 8080, announce=None, **kw):
    """Blocking: serve until interrupted. announce(bridge) is called once it listens."""
    async def main():
        bridge = Bridge(port, host, http_port, **kw)
        await bridge.start()
        if announce:
            announce(bridge)
        try:
            await asyncio.Event().wait()
        finally:
            await bridge.stop()
    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        pass


class BridgeThread:
    """A bridge on its own event loop in a thread (tests, and launchers that run other things)."""

    def __init__(self, port: str, host: str = "127.0.0.1", http_port: int = 0, **kw):
        self.loop = asyncio.new_event_loop()
        self.bridge = Bridge(port, host, http_port, **kw)
        self._ready = threading.Event()
        self._error = None
        self.thread = threading.Thread(target=self._run, name="redarm-bridge", daemon=True)
        self.thread.start()
        self._ready.wait(10)
        if self._error:
            raise self._error

    def _run(self):
        asyncio.set_event_loop(self.loop)
        try:
            self.loop.run_until_complete(self.bridge.start())
        except Exception as exc:  # reported to the constructor's caller
            self._error = exc
            self._ready.set()
            return
        self._ready.set()
        self.loop.run_forever()

    @property
    def url(self) -> str:
        return self.bridge.url

    @property
    def ws_url(self) -> str:
        return self.bridge.url.replace("http://", "ws://") + "ws"

    def call(self, fn, *args):
        """Run fn(*args) on the bridge's loop and return its result (for tests' inspection)."""
        async def _c():
            return fn(*args)
        return asyncio.run_coroutine_threadsafe(_c(), self.loop).result(5)

    def stop(self):
        if self.loop.is_running():
            asyncio.run_coroutine_threadsafe(self.bridge.stop(), self.loop).result(10)
            self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(5)
