"""The WebSocket bridge of docs/websocket.md on the host: `redarm serve`, and `redarm sim` with the UI.

serve(port, host, http_port) blocks, serving web-ui, /protocol.json, /arm.json and /ws for the
Mega on `port` (a device or the virtual robot's pty). BridgeThread runs one in the background.
"""
from .hub import Policy
from .server import Bridge, BridgeThread, run


def serve(port: str, host: str = "127.0.0.1", http_port: int = 8080, announce=None, **kw) -> None:
    """Serve until interrupted; announce(bridge) (default: print the address) once listening."""
    if announce is None:
        def announce(bridge):
            print(f"redarm: web UI at {bridge.url} (Mega on {port}); Ctrl-C stops", flush=True)
    run(port, host, http_port, announce=announce, **kw)


__all__ = ["Bridge", "BridgeThread", "Policy", "serve"]
