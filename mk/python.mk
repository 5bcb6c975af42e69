# The pytest suites under test/python (host unit tests, end-to-end on the simulator, bridge,
# browser, vision). They run last in `make test`; pytest's summary line closes the output.
PYTEST_ARGS ?=
.PHONY: pytest
pytest: venv
	$(PY) -m pytest -q test/python $(PYTEST_ARGS)
