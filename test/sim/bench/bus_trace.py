"""The virtual robot's trace read as bus and USB timing: HerkuleX packets on the bus, S_JOG
start and end cycles, a line's newline, a status read in flight. Shared by bench_firmware.py
and the e2e timing tests."""

CPU_HZ = 16_000_000
FRAME_S = 10 / 117647.0  # one 8N1 frame at 115200 with U2X (UBRR 16)


def packets(stream):
    i = 0
    while i + 7 <= len(stream):
        if stream[i] == 0xFF and stream[i + 1] == 0xFF and 7 <= stream[i + 2] <= 223:
            yield i, stream[i + 4]
            i += stream[i + 2]
        else:
            i += 1


def bus_tx_bytes(events, since_cyc=0):
    """(cycle, byte) of every bus byte the MCU sent after since_cyc (1 frame apart in a burst)."""
    out = []
    for e in events:
        if e["kind"] == "uart" and e["port"] == "bus" and e["dir"] == "tx" and e["cyc"] >= since_cyc:
            data = bytes.fromhex(e["hex"])
            for k, b in enumerate(data):
                out.append((e["cyc"] + round(k * FRAME_S * CPU_HZ), b))
    return out


def sjog_times(events, since_cyc=0):
    stream = bus_tx_bytes(events, since_cyc)
    raw = bytes(b for _, b in stream)
    return [stream[i][0] for i, cmd in packets(raw) if cmd == 0x06]


def sjog_ends(events, since_cyc=0):
    """Cycle of the stop bit of each S_JOG's last byte: when the servos have the whole packet
    (the header may go out before the body is computed; this is where the packet ends)."""
    stream = bus_tx_bytes(events, since_cyc)
    raw = bytes(b for _, b in stream)
    return [stream[i + raw[i + 2] - 1][0] + round(FRAME_S * CPU_HZ) for i, cmd in packets(raw)
            if cmd == 0x06 and i + raw[i + 2] <= len(stream)]


def line_end_cycle(events):
    """Cycle of the stop bit of the first newline the MCU received in events."""
    rx = [e for e in events if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "rx"]
    stream = [(e["cyc"] + round(i * FRAME_S * CPU_HZ), b) for e in rx
              for i, b in enumerate(bytes.fromhex(e["hex"]))]
    return next(c for c, b in stream if b == 0x0A) + round(FRAME_S * CPU_HZ)


def poll_in_flight(events, at_cyc):
    """True when a status read (RAM_READ) went out on the bus less than its reply's time before at_cyc."""
    stream = [(c, b) for c, b in bus_tx_bytes(events) if c < at_cyc]
    raw = bytes(b for _, b in stream)
    reads = [stream[i][0] for i, cmd in packets(raw) if cmd == 0x04]
    return bool(reads) and at_cyc - reads[-1] < round(0.006 * CPU_HZ)
