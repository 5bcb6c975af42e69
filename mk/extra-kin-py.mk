# kin-py: host kinematics benchmarks (`make bench`); the pytest suite runs with the others.
.PHONY: bench-kin-py
bench-kin-py: venv
	$(VENV)/bin/redarm bench fk_numpy ik_round_trip ik_nearest
BENCH_STEPS += bench-kin-py
