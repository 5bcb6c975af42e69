# HerkuleX area. Its native suite (test/native/test_herkulex/) is built by mk/native.mk like
# every other; it compiles the servo model (test/sim/models/) through model_sources.cpp.
.PHONY: test-herkulex
test-herkulex: $(BUILD)/native/test_herkulex
	$(BUILD)/native/test_herkulex --gtest_brief=1

# The driver built for the ATmega2560 and run on the virtual robot (bench, not part of `make test`:
# the simulator's end-to-end suite drives the same code inside the kernel). The kernel replaces
# Arduino's HardwareSerial; this check uses it, so it builds its own copy.
HX_AVR_DIR := $(BUILD)/herkulex-avr
HX_AVR_ELF := $(HX_AVR_DIR)/hx_avr_check.elf
HX_AVR_SRCS := test/native/test_herkulex/avr/hx_avr_check.cpp \
  $(sort $(wildcard firmware/mega-kernel/src/herkulex/*.cpp))
HX_AVR_SERIAL := $(patsubst $(ARDUINO_AVR)/cores/arduino/%.cpp,$(HX_AVR_DIR)/core/%.o,\
  $(wildcard $(ARDUINO_AVR)/cores/arduino/HardwareSerial*.cpp))
$(HX_AVR_DIR)/core/%.o: $(ARDUINO_AVR)/cores/arduino/%.cpp
	@mkdir -p $(dir $@)
	$(AVR_CXX) $(AVR_COMMON) $(CORE_CXXFLAGS) -c $< -o $@
# Our objects without LTO, so the profiled entry points keep their symbols (not inlined).
HX_AVR_OBJS := $(patsubst %.cpp,$(HX_AVR_DIR)/obj/%.o,$(HX_AVR_SRCS))
$(HX_AVR_DIR)/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(AVR_CXX) $(AVR_MCU_FLAGS) -Os -std=gnu++14 -fno-exceptions -fno-threadsafe-statics \
	  -ffunction-sections -fdata-sections -Wall -Wextra -Wno-unused-parameter -MMD -MP \
	  -I$(ARDUINO_AVR)/cores/arduino -I$(ARDUINO_AVR)/variants/mega -Ifirmware/mega-kernel/src \
	  -c $< -o $@
$(HX_AVR_ELF): $(HX_AVR_OBJS) $(CORE_OBJS) $(HX_AVR_SERIAL)
	$(AVR_CXX) $(AVR_MCU_FLAGS) -Os -flto -fuse-linker-plugin -Wl,--gc-sections $^ -lm -o $@
-include $(shell find $(HX_AVR_DIR)/obj -name '*.d' 2>/dev/null)
.PHONY: bench-herkulex
bench-herkulex: $(HX_AVR_ELF) sim-harness
	python3 test/native/test_herkulex/avr/run_avr_check.py $(HX_AVR_ELF) $(SIM_BIN)
BENCH_STEPS += bench-herkulex
