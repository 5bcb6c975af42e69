# The virtual robot: the simavr harness (test/sim/), its probe firmware, `make sim`, and the
# cycle-exact firmware benchmark. The herkulex area's servo models (test/sim/models/) are
# linked in when present; until then the harness's own stand-in bus is used.
SIM_BUILD := $(BUILD)/sim
SIM_BIN := $(SIM_BUILD)/redarm-sim
SIM_SRCS := $(sort $(wildcard test/sim/harness/*.cpp))
SIM_MODEL_SRCS := $(sort $(wildcard test/sim/models/*.cpp))
SIM_CXXFLAGS := -std=gnu++14 -O2 -g -Wall -Wextra -Wno-unused-parameter \
  -Wno-missing-field-initializers $(shell pkg-config --cflags simavr 2>/dev/null || echo -I/usr/include/simavr) \
  -Itest/sim/harness -Itest/sim/models $(if $(SIM_MODEL_SRCS),-DVR_HAVE_HERKULEX_MODEL=1)
SIM_LIBS := $(shell pkg-config --libs simavr 2>/dev/null || echo -lsimavr) -lelf -lutil
SIM_OBJS := $(patsubst %.cpp,$(SIM_BUILD)/obj/%.o,$(SIM_SRCS) $(SIM_MODEL_SRCS))
SIM_PROBE := $(SIM_BUILD)/probe_fw.elf

$(SIM_BUILD)/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(SIM_CXXFLAGS) -MMD -MP -c $< -o $@
$(SIM_BIN): $(SIM_OBJS)
	$(CXX) $^ -o $@ $(SIM_LIBS)
$(SIM_PROBE): test/sim/fixtures/probe_fw.c
	@mkdir -p $(dir $@)
	avr-gcc -mmcu=atmega2560 -DF_CPU=16000000UL -Os -g -Wall -Wextra $< -o $@

.PHONY: sim sim-run sim-harness sim-e2e bench-firmware
sim-harness: $(SIM_BIN) $(SIM_PROBE)

# make sim: the packages (a second make then reads the installed core, as `make test`
# does), firmware, harness, venv, then the virtual robot with the web UI until Ctrl-C.
sim: deps
	@$(MAKE) --no-print-directory sim-run
sim-run: firmware sim-harness venv
	$(VENV)/bin/redarm sim

# The end-to-end suite alone (it also runs inside `make test`'s pytest step).
sim-e2e: firmware sim-harness venv
	$(PY) -m pytest -q test/python/e2e $(PYTEST_ARGS)

bench-firmware: firmware sim-harness venv
	$(PY) test/sim/bench/bench_firmware.py --out $(BUILD)/bench/firmware.json

# pytest (the last step of make test) needs the ELF and the harness already built, also
# under make -j.
TEST_STEPS += sim-harness
pytest: firmware sim-harness
BENCH_STEPS += bench-firmware
-include $(shell find $(SIM_BUILD)/obj -name '*.d' 2>/dev/null)
