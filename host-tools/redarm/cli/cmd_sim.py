"""`redarm sim`: the virtual robot (the kernel ELF on simavr) with, unless --headless, the web UI."""
import importlib.util
import json
import signal
import subprocess
import sys
import time

from ..errors import RedarmError
from ..paths import FIRMWARE_ELF


def register(sub):
    p = sub.add_parser(
        "sim", help="run the virtual robot: the kernel firmware on a simulated ATmega2560",
        description="Runs build/mega-kernel/firmware.elf on simavr with HerkuleX and FT90M models. "
        "The USB and Wi-Fi UARTs appear as ptys (open them with `redarm term`, screen or pyserial). "
        "Builds nothing: run `make firmware sim-harness` first (or `make sim`).")
    p.add_argument("--headless", action="store_true",
                   help="no web bridge; print one JSON line (usb, wifi, trace, control) and run until killed")
    p.add_argument("--fast", action="store_true", help="run as fast as possible, not at wall-clock speed")
    p.add_argument("--elf", default=str(FIRMWARE_ELF), help="firmware to run (default: %(default)s)")
    p.add_argument("--trace", help="trace file (default: a file in a temporary folder)")
    p.add_argument("--http", default="127.0.0.1:8080", help="web UI address (default: %(default)s)")
    p.add_argument("--bridge-port", choices=["wifi", "usb"], default="wifi",
                   help="which UART the web bridge drives (default: wifi, like the D1 mini)")
    p.add_argument("--gdb", type=int, default=0, metavar="PORT", help="gdb stub on PORT")
    p.add_argument("--inject", action="append", default=[], metavar="'T_S CMD'",
                   help="fault at a simulated time, e.g. '2.5 servo 3 overload' (repeatable)")
    p.add_argument("--script", help="file of 'T_S CMD' fault lines")
    p.add_argument("--servo-ids", help="ids of the four bus servos (default 1,2,3,4)")
    p.add_argument("--eeprom", help="EEPROM image kept across runs (settings survive M500)")
    p.set_defaults(func=run)


def _bridge_available() -> bool:
    return importlib.util.find_spec("redarm.cli.cmd_serve") is not None


def run(args) -> int:
    from ..sim import SimProcess

    sim = SimProcess(elf=args.elf, fast=args.fast, trace=args.trace, gdb_port=args.gdb,
                     inject=args.inject, script=args.script, servo_ids=args.servo_ids,
                     eeprom=args.eeprom)
    children = [sim.proc]
    bridge = None
    stopping = {"flag": False}

    def stop(signum, frame):
        stopping["flag"] = True

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    info = {"usb": sim.usb, "wifi": sim.wifi, "trace": str(sim.trace_path),
            "control": str(sim.control_path), "gdb": args.gdb or None, "pid": sim.proc.pid,
            "elf": args.elf, "fast": args.fast}
    try:
        if not args.headless:
            if _bridge_available():
                port = sim.wifi if args.bridge_port == "wifi" else sim.usb
                bridge = subprocess.Popen([sys.executable, "-m", "redarm", "serve", port,
                                           "--http", args.http]
                                          + (["--wifi-link"] if args.bridge_port == "wifi" else []))
                children.append(bridge)
                info["http"] = f"http://{args.http}/"
            else:
                print("redarm sim: the web bridge (`redarm serve`) is not in this checkout yet; "
                      "running headless", file=sys.stderr)
        if args.headless:
            print(json.dumps(info), flush=True)
        else:
            print(f"virtual robot running ({'fast' if args.fast else 'real time'})")
            print(f"  USB serial : {sim.usb}    (e.g. redarm term {sim.usb})")
            print(f"  Wi-Fi UART : {sim.wifi}")
            print(f"  trace      : {sim.trace_path}")
            if "http" in info:
                print(f"  web UI     : open {info['http']}")
            print("Ctrl-C to stop.", flush=True)
        while not stopping["flag"]:
            if sim.proc.poll() is not None:
                raise RedarmError(f"the simulator exited (status {sim.proc.returncode})")
            if bridge is not None and bridge.poll() is not None:
                raise RedarmError(f"the web bridge exited (status {bridge.returncode})")
            time.sleep(0.1)
    finally:
        if bridge is not None and bridge.poll() is None:
            bridge.terminate()
            try:
                bridge.wait(5)
            except subprocess.TimeoutExpired:
                bridge.kill()
        sim.stop()
    return 0
