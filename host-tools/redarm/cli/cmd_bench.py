"""`redarm bench`: run the registered benchmarks (redarm/benchmarks/bench_*.py) and print their figures."""
from ..errors import InputError
from . import emit_json


def register(sub):
    p = sub.add_parser("bench", help="benchmarks (measurements, not tests): kinematics and more",
                       description="Runs the named benchmarks of redarm.benchmarks (all by default).")
    p.add_argument("names", nargs="*", metavar="NAME", help="benchmarks to run (default: all)")
    p.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    p.add_argument("--quick", action="store_true", help="smaller workloads (for tests and smoke runs)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..benchmarks import discover

    registry = discover()
    if args.list:
        for b in registry.values():
            print(f"{b.name:<24} {b.help}")
        return 0
    unknown = [n for n in args.names if n not in registry]
    if unknown:
        raise InputError(f"unknown benchmark(s) {', '.join(unknown)}; known: {', '.join(registry)}")
    results = {}
    for name in args.names or list(registry):
        b = registry[name]
        results[name] = b.func(args.quick)
        if not args.json:
            figures = ", ".join(f"{k}={v}" for k, v in results[name].items())
            print(f"{name}: {figures}", flush=True)
    if args.json:
        emit_json({"quick": args.quick, "benchmarks": results})
    return 0
