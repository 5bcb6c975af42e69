"""Where the repository's shared files live, seen from the installed (editable) package."""
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parents[1]
ARM_JSON = REPO_ROOT / "config" / "arm.json"
PROTOCOL_JSON = REPO_ROOT / "docs" / "protocol.json"
WEB_UI_DIR = REPO_ROOT / "web-ui"
BUILD_DIR = REPO_ROOT / "build"
FIRMWARE_ELF = BUILD_DIR / "mega-kernel" / "firmware.elf"
