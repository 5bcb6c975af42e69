"""HTTP side of the bridge: web-ui files, /protocol.json and /arm.json, gzipped, with ETags."""
import gzip
import hashlib
import mimetypes
from pathlib import Path

from aiohttp import web

from ..paths import ARM_JSON, PROTOCOL_JSON, WEB_UI_DIR

TYPES = {".js": "text/javascript", ".mjs": "text/javascript", ".css": "text/css",
         ".html": "text/html", ".json": "application/json", ".svg": "image/svg+xml",
         ".webmanifest": "application/manifest+json"}


class StaticFiles:
    """Reads files on demand and keeps (identity, gzip, etag) per (path, mtime, size)."""

    def __init__(self, ui_dir: Path = WEB_UI_DIR, protocol_json: Path = PROTOCOL_JSON,
                 arm_json: Path = ARM_JSON):
        self.ui_dir = Path(ui_dir).resolve()
        self.special = {"/protocol.json": Path(protocol_json), "/arm.json": Path(arm_json)}
        self.cache = {}

    def resolve(self, url_path: str):
        if url_path in self.special:
            return self.special[url_path]
        rel = url_path.lstrip("/") or "index.html"
        path = (self.ui_dir / rel).resolve()
        if self.ui_dir not in path.parents and path != self.ui_dir:
            return None  # no way out of web-ui/
        if path.is_dir():
            path = path / "index.html"
        return path

    def load(self, path: Path):
        st = path.stat()
        key = (str(path), st.st_mtime_ns, st.st_size)
        hit = self.cache.get(str(path))
        if hit and hit[0] == key:
            return hit[1]
        body = path.read_bytes()
        entry = (body, gzip.compress(body, 9, mtime=0), '"' + hashlib.sha1(body).hexdigest()[:16] + '"')
        self.cache[str(path)] = (key, entry)
        return entry

    async def handle(self, request: web.Request) -> web.StreamResponse:
        path = self.resolve(request.path)
        if path is None or not path.is_file():
            what = "the kernel's command table is not built yet" if request.path == "/protocol.json" else "not found"
            raise web.HTTPNotFound(text=f"{request.path}: {what}\n")
        body, gz, etag = self.load(path)
        ctype = TYPES.get(path.suffix) or mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        headers = {"ETag": etag, "Cache-Control": "no-cache", "Vary": "Accept-Encoding",
                   "Content-Type": ctype + ("; charset=utf-8" if ctype.startswith("text/") or ctype.endswith("json") else "")}
        if etag in request.headers.get("If-None-Match", ""):
            return web.Response(status=304, headers={k: headers[k] for k in ("ETag", "Cache-Control", "Vary")})
        if "gzip" in request.headers.get("Accept-Encoding", "") and len(gz) < len(body):
            headers["Content-Encoding"] = "gzip"
            body = gz
        return web.Response(body=body, headers=headers)
