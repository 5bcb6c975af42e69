"""Shared pytest fixtures and paths; each area's suite lives in a subfolder of test/python."""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "test-artifacts"
sys.path.insert(0, str(ROOT / "host-tools"))
