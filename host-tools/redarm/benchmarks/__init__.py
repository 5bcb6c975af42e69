"""A registry of named benchmarks: `redarm bench` runs them; any area adds its own.

To add one, create redarm/benchmarks/bench_<area>.py with functions decorated by
`@benchmark("name", "what it measures")`; each takes `quick: bool` and returns a dict of
figures (numbers in the units their keys name, plus optional "target" and "ok" entries).
Benchmarks are measurements, not tests: they report, they do not fail the build.
"""
import importlib
import pkgutil
import time
from dataclasses import dataclass
from typing import Callable

REGISTRY = {}


@dataclass
class Benchmark:
    name: str
    help: str
    func: Callable


def benchmark(name: str, help: str = ""):
    def wrap(func):
        if name in REGISTRY:
            raise ValueError(f"benchmark {name!r} registered twice")
        REGISTRY[name] = Benchmark(name, help, func)
        return func
    return wrap


def discover() -> dict:
    """Import every redarm.benchmarks.bench_* module; returns the registry."""
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("bench_"):
            importlib.import_module(f"{__name__}.{info.name}")
    return REGISTRY


def best_of(func, repeat: int) -> float:
    """Best wall time of `repeat` runs in seconds (the least disturbed by a shared machine)."""
    return best_wall_and_cpu(func, repeat)[0]


def best_wall_and_cpu(func, repeat: int) -> tuple:
    """Best wall time and best process CPU time of `repeat` runs, in seconds. On a machine
    shared by several users the CPU time is the steadier figure: it leaves out the time the
    process waited for a core."""
    wall = cpu = float("inf")
    for _ in range(max(1, repeat)):
        w0, c0 = time.perf_counter(), time.process_time()
        func()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu
