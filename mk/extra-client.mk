# The client area: its pytest suite (test/python/client) runs in `make test`'s pytest step; the
# terminal test drives `redarm term` in tmux, so tmux is a test dependency.
APT_PACKAGES += tmux
.PHONY: test-client
test-client: venv
	$(PY) -m pytest -q test/python/client

# make bench: how fast the client streams (lines/s to the fake kernel over a pty, clean and 1 % corrupt)
.PHONY: bench-client
bench-client: venv
	$(PY) test/python/client/bench_stream.py
BENCH_STEPS += bench-client
