"""redarm: host tools for the planar redundant anthropomorphic arm (see the README)."""

__version__ = "0.1.0"
