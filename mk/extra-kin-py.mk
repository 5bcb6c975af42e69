# kin-py: host kinematics benchmarks (`make bench`); the pytest suite runs with the others.
.PHONY: bench-kin-py
bench-kin-py: venv
	$(VENV)/bin/redarm bench fk_numpy ik_round_trip ik_sampled_360 ik_nearest
BENCH_STEPS += bench-kin-py
# tools/gen_vectors.py needs numpy from the venv, also under make -j
generate check-generated: venv
