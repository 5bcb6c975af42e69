# vision: its pytest suite (test/python/vision, with the end-to-end follow run on the virtual
# robot) runs in `make test`'s pytest step; `make bench` times detection and frame-to-wire.
.PHONY: test-vision bench-vision
test-vision: venv
	$(PY) -m pytest -q test/python/vision
bench-vision: venv firmware sim-harness
	$(VENV)/bin/redarm bench vision_locate vision_frame_to_wire
BENCH_STEPS += bench-vision
