"""Fixtures of the end-to-end suite: the harness on its probe firmware, or on the kernel ELF."""
import pytest

from redarm.paths import BUILD_DIR
from redarm.sim import HARNESS, SimProcess, TraceReader

PROBE_ELF = BUILD_DIR / "sim" / "probe_fw.elf"


def require_built(elf):
    if not HARNESS.exists() or not elf.exists():
        pytest.fail(f"{HARNESS} or {elf} missing: run `make firmware sim-harness` (make test does)")


@pytest.fixture
def probe():
    """The harness running the probe firmware (fast), with its trace reader."""
    require_built(PROBE_ELF)
    log = open(BUILD_DIR / "sim" / "probe-harness.log", "a")
    sim = SimProcess(elf=PROBE_ELF, fast=True, stderr=log)
    sim.trace = TraceReader(sim.trace_path)
    yield sim
    sim.stop()
    log.close()


@pytest.fixture(scope="module")
def robot():
    """The kernel ELF on the virtual robot (fast), one boot per test module."""
    from .robot import kernel_or_skip
    r = kernel_or_skip()
    yield r
    r.close()
