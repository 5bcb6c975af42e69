"""`redarm serve PORT [--http HOST:PORT]`: the web UI and the /ws bridge for a Mega on USB or the virtual robot."""
import json
import logging

from ..errors import InputError


def register(sub):
    p = sub.add_parser("serve", help="serve the web UI and the WebSocket bridge for a Mega on a serial port",
                       description="Serve web-ui/, /protocol.json, /arm.json and the WebSocket protocol of "
                                   "docs/websocket.md on /ws, proxying to the Mega on PORT (a device such as "
                                   "/dev/ttyACM0, or the pty of `redarm sim --headless`).")
    p.add_argument("port", metavar="PORT", help="serial device or pty of the Mega")
    p.add_argument("--http", default="127.0.0.1:8080", metavar="HOST:PORT",
                   help="address to listen on (default 127.0.0.1:8080; 0.0.0.0:8080 for the whole network)")
    p.add_argument("--baud", type=int, default=115200, help="serial speed (default 115200)")
    p.add_argument("--max-clients", type=int, default=8, help="WebSocket client cap (default 8)")
    p.add_argument("--pin", default="", help="PIN a client must give to take control (default: none)")
    p.add_argument("--status-ms", type=int, default=100, help="status poll period while clients are connected")
    p.add_argument("--wifi-link", action="store_true",
                   help="act as the D1 mini on the Mega's Wi-Fi UART: send M2700 (link state, clients) every 5 s "
                        "and keep its replies from the clients (for the virtual robot's wifi pty)")
    p.add_argument("--json", action="store_true", help="print the address as one JSON line once listening")
    p.add_argument("-v", "--verbose", action="store_true", help="log connections and link changes")
    p.set_defaults(func=run)


def parse_http(text: str):
    host, sep, port = text.rpartition(":")
    if not sep or not host:
        raise InputError(f"--http wants HOST:PORT, got {text!r}")
    try:
        port_n = int(port)
    except ValueError:
        raise InputError(f"--http port must be a number, got {port!r}") from None
    if not 0 <= port_n <= 65535:
        raise InputError(f"--http port {port_n} is out of range")
    return host, port_n


def run(args) -> int:
    from ..bridge import Policy, serve
    from ..bridge.server import line_max_from_protocol

    host, http_port = parse_http(args.http)
    if not 1 <= args.max_clients <= 64:
        raise InputError("--max-clients must be 1..64")
    if not 20 <= args.status_ms <= 10000:
        raise InputError("--status-ms must be 20..10000")
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="redarm serve: %(message)s")
    policy = Policy(max_clients=args.max_clients, pin=args.pin, status_ms=args.status_ms,
                    line_max=line_max_from_protocol(), wifi_link=args.wifi_link)

    def announce(bridge):
        if args.json:
            print(json.dumps({"url": bridge.url, "ws": bridge.url.replace("http", "ws", 1) + "ws",
                              "port": args.port}), flush=True)
        else:
            print(f"redarm serve: open {bridge.url} (Mega on {args.port}); Ctrl-C stops", flush=True)

    try:
        serve(args.port, host, http_port, announce=announce, baud=args.baud, policy=policy)
    except OSError as exc:
        raise InputError(f"cannot listen on {args.http}: {exc.strerror or exc}") from None
    return 0
