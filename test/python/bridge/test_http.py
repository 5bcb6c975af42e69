"""HTTP next to /ws: the UI gzipped with ETags, /protocol.json and /arm.json, no way out of web-ui/."""
import gzip
import json
import urllib.error
import urllib.request

import pytest

from redarm.paths import ARM_JSON, WEB_UI_DIR


def get(url, **headers):
    req = urllib.request.Request(url, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def test_index_gzip_etag_and_304(bridge):
    st, h, body = get(bridge.url, **{"Accept-Encoding": "gzip"})
    assert st == 200 and h["Content-Encoding"] == "gzip" and h["Content-Type"].startswith("text/html")
    assert gzip.decompress(body) == (WEB_UI_DIR / "index.html").read_bytes()
    assert h["Cache-Control"] == "no-cache" and h["ETag"]
    st, h2, body = get(bridge.url, **{"If-None-Match": h["ETag"]})
    assert st == 304 and body == b""
    st, h3, body = get(bridge.url + "js/main.js")
    assert st == 200 and "Content-Encoding" not in h3 and h3["Content-Type"].startswith("text/javascript")


def test_arm_and_protocol_json(bridge):
    st, _, body = get(bridge.url + "arm.json")
    assert st == 200 and json.loads(body) == json.loads(ARM_JSON.read_text())
    st, _, body = get(bridge.url + "protocol.json")
    assert st == 200 and json.loads(body)["protocol"] == "redarm"


@pytest.mark.parametrize("path", ["../config/arm.json", "%2e%2e/config/arm.json", "js/../../README.md", "nope.js"])
def test_no_escape_from_web_ui(bridge, path):
    st, _, _ = get(bridge.url + path)
    assert st == 404


def test_whole_ui_under_60_kb_gzipped():
    total = sum(len(gzip.compress(p.read_bytes(), 9)) for p in WEB_UI_DIR.rglob("*")
                if p.is_file() and p.suffix != ".md")
    print(f"web-ui gzipped: {total} bytes")
    assert total < 60 * 1024


@pytest.mark.parametrize("http", ["nonsense", "127.0.0.1:99999", ":8080", "127.0.0.1:port"])
def test_serve_rejects_a_bad_address_in_one_line(http):
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "redarm", "serve", "/dev/null", "--http", http],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "--http" in out.stderr, out.stderr
