# planners: the thesis workloads beside the thesis's figures (`make bench`); pytest runs with the others.
.PHONY: bench-planners
bench-planners: venv
	$(VENV)/bin/redarm bench p2p_build p2p_query p2p_unreachable p2p_build_30 trajectory_arc dynamic_replan
BENCH_STEPS += bench-planners
