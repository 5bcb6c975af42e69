# Files generated from a single source and checked in: regenerate with `make generate`,
# and `make test` fails when a checked-in copy is stale. Areas append to GENERATORS.
GENERATORS := tools/gen_arm_header.py
GENERATORS += tools/gen_vectors.py
GENERATORS += tools/gen_fx_tables.py
.PHONY: generate check-generated
generate: venv
	@for g in $(GENERATORS); do $(PY) $$g || exit 1; done
check-generated: venv
	@for g in $(GENERATORS); do $(PY) $$g --check || exit 1; done
	@echo "generated files are up to date"
TEST_STEPS += check-generated
