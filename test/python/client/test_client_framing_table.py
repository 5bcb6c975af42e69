"""The wire grammar and the table checks, without a robot."""
import json

import pytest

from redarm.client import CommandInvalid, TableError, Table
from redarm.client.framing import Data, Event, Reply, checksum, classify, numbered
from redarm.client.program import check_lines, load_program
from redarm import paths


def test_checksum_matches_marlin():
    # Marlin's documented example: N3 T0*57
    assert checksum("N3 T0") == 57
    assert numbered(3, "T0") == "N3 T0*57"


def test_classify_replies_events_data():
    ok = classify("ok Q:12 N:7")
    assert isinstance(ok, Reply) and ok.ok and ok.free_slots == 12 and ok.tokens["N"] == "7"
    err = classify("error:5 target unreachable")
    assert isinstance(err, Reply) and not err.ok and err.code == 5 and err.text == "target unreachable"
    assert err.resend is None
    rs = classify("error:2 resend:41 checksum mismatch")
    assert rs.code == 2 and rs.resend == 41 and rs.text == "checksum mismatch"
    ev = classify("@status state:idle X:1.5 Q:3")
    assert isinstance(ev, Event) and ev.kind == "status" and ev.tokens["X"] == "1.5" and ev.free_slots == 3
    assert isinstance(classify("X:1 Y:2"), Data)
    assert isinstance(classify("okay then"), Data)      # not `ok` followed by a space
    assert isinstance(classify("error:bad"), Data)      # no code: not a reply the grammar knows


def test_normalise_accepts_and_canonicalises(table):
    assert table.normalise("g0 x10 y-5.5 ; comment") == "G0 X10 Y-5.5"
    assert table.normalise("G00X10Y20") == "G0 X10 Y20"
    assert table.normalise("  (only a comment)  ") is None
    assert table.normalise("") is None
    assert table.normalise("G4 P500") == "G4 P500"


@pytest.mark.parametrize("line, reason", [
    ("G99 X1", "unknown command G99"),
    ("G0 Q5", "takes no Q"),
    ("G0 Xabc", "not a number"),
    ("G0 Xnan", "not a finite number"),
    ("G0 X1 X2", "given twice"),
    ("G4 P1.5", "whole number"),
    ("G4 P-1", "must not be negative"),
    ("G4", "needs P"),
    ("M280 P3 S10", "outside"),
    ("G0 X1 !", "acts on it at once"),
    ("N5 G0 X1", "added by the client"),
    ("G0 X1*33", "checksums are added"),
    ("hello", "must start with a command"),
    ("G0 X" + "1" * 100, "longer than"),
    ("G0 X1\x01", "non-printable"),
])
def test_normalise_rejects(table, line, reason):
    with pytest.raises(CommandInvalid, match=reason):
        table.normalise(line)


def test_error_names_come_from_the_table(table):
    assert table.error_name(12) == "unreachable"
    assert table.error_text(5) == "checksum mismatch"
    assert table.error_name(999) == "unknown"


def test_bad_tables_are_one_clear_error(tmp_path):
    with pytest.raises(TableError, match="missing"):
        Table.load(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(TableError, match="cannot read"):
        Table.load(bad)
    bad.write_text(json.dumps({"protocol": "redarm"}))
    with pytest.raises(TableError, match="no `commands`"):
        Table.load(bad)


def test_program_reports_first_bad_line_and_count(table, tmp_path):
    f = tmp_path / "job.gcode"
    f.write_text("G0 X1 Y1\nG99\nM114\nG0 Qx\n")
    with pytest.raises(CommandInvalid) as info:
        load_program(f, table)
    msg = str(info.value)
    assert msg.startswith(f"{f}:2: unknown command G99") and "1 more bad line" in msg and "nothing was sent" in msg
    good = check_lines(["; header", "G0 X1 Y1", "", "M400"], table, source="x")
    assert good.commands == ["G0 X1 Y1", "M400"] and good.linenos == [2, 4]


def test_program_rejects_binary_and_missing(table, tmp_path):
    from redarm.errors import InputError
    f = tmp_path / "bin.gcode"
    f.write_bytes(b"G0 X1\n\x00\x01\x02\xff")
    with pytest.raises(InputError, match="binary"):
        load_program(f, table)
    with pytest.raises(InputError, match="no such file"):
        load_program(tmp_path / "nope.gcode", table)


@pytest.mark.skipif(not paths.PROTOCOL_JSON.exists(), reason="the kernel's docs/protocol.json has not landed")
def test_the_kernels_table_loads_and_has_what_the_client_uses():
    t = Table.load()
    for code in ("G0", "G1", "M114", "M400", "M17", "M18", "M115"):
        assert t.has(code), code
    assert {"!", "?"} <= set(t.realtime)
    assert t.errors, "error codes listed"
