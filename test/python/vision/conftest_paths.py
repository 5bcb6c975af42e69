"""Where the vision suite keeps its artifacts (git-ignored test-artifacts/vision/)."""
from pathlib import Path

ARTIFACTS = Path(__file__).resolve().parents[3] / "test-artifacts"
