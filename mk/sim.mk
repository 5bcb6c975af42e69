# The virtual robot: arrives with the simulator issue. Until then `make sim` says so.
.PHONY: sim
sim:
	@echo "make sim: the virtual robot is not built yet (simulator issue open)" >&2; exit 1
