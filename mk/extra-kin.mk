# kin-cpp: benchmarks of the C++ kinematics, natively and on the ATmega2560 (simavr).
KIN_SRCS := $(sort $(wildcard firmware/mega-kernel/src/kinematics/*.cpp))
KIN_NATIVE_OBJS := $(patsubst %.cpp,$(NATIVE_OBJ)/%.o,$(KIN_SRCS))

$(BUILD)/bench/kin_native_bench: test/bench/kin_native_bench.cpp $(KIN_NATIVE_OBJS)
	@mkdir -p $(dir $@)
	$(NATIVE_CXX) $(NATIVE_CXXFLAGS) $^ -o $@

.PHONY: bench-kin-native
bench-kin-native: $(BUILD)/bench/kin_native_bench
	@$<
BENCH_STEPS += bench-kin-native

# The AVR bench: kinematics + test/bench/avr_kin_bench.cpp, no Arduino core, on simavr.
# simavr shows UART0 lines on stderr in colour, '\n' as '.': stripped here.
KIN_AVR_BENCH := $(BUILD)/bench/avr_kin_bench.elf
$(KIN_AVR_BENCH): test/bench/avr_kin_bench.cpp test/bench/avr_uart.h $(KIN_SRCS) $(wildcard firmware/mega-kernel/src/kinematics/*.h)
	@mkdir -p $(dir $@)
	$(AVR_CXX) $(AVR_MCU_FLAGS) -Os -flto -std=gnu++14 -fno-exceptions -fno-threadsafe-statics \
	  -Wall -Wextra -Werror -Wno-unused-parameter -Ifirmware/mega-kernel/src \
	  test/bench/avr_kin_bench.cpp $(KIN_SRCS) -Wl,--gc-sections -lm -o $@

.PHONY: bench-kin-avr
bench-kin-avr: $(KIN_AVR_BENCH)
	@timeout 600 simavr -m atmega2560 -f 16000000 $< 2>&1 >/dev/null | \
	  sed -e 's/\x1b\[[0-9;]*m//g' -e 's/\.$$//' -e '/^$$/d'
BENCH_STEPS += bench-kin-avr

# The fixed-point kinematics give the same bits on the ATmega2560 as natively (16-bit int on
# the AVR is invisible to the native tests): the same cases built both ways, hashes compared.
FX_CASES_NATIVE := $(BUILD)/kin_avr/fx_cases_native
FX_CASES_AVR := $(BUILD)/kin_avr/fx_cases_avr.elf
FX_CASES_DEPS := $(wildcard test/kin_avr/*.h) test/bench/avr_uart.h $(KIN_SRCS) $(wildcard firmware/mega-kernel/src/kinematics/*.h)
$(FX_CASES_NATIVE): test/kin_avr/fx_cases_native.cpp $(FX_CASES_DEPS)
	@mkdir -p $(dir $@)
	$(NATIVE_CXX) $(NATIVE_CXXFLAGS) test/kin_avr/fx_cases_native.cpp $(KIN_SRCS) -o $@
$(FX_CASES_AVR): test/kin_avr/fx_cases_avr.cpp $(FX_CASES_DEPS)
	@mkdir -p $(dir $@)
	$(AVR_CXX) $(AVR_MCU_FLAGS) -Os -flto -std=gnu++14 -fno-exceptions -fno-threadsafe-statics \
	  -Wall -Wextra -Werror -Wno-unused-parameter -Ifirmware/mega-kernel/src \
	  test/kin_avr/fx_cases_avr.cpp $(KIN_SRCS) -Wl,--gc-sections -lm -o $@

.PHONY: test-fx-avr
test-fx-avr: $(FX_CASES_NATIVE) $(FX_CASES_AVR)
	@native="$$($(FX_CASES_NATIVE))"; \
	avr="$$(timeout 300 simavr -m atmega2560 -f 16000000 $(FX_CASES_AVR) 2>&1 >/dev/null | \
	  sed -e 's/\x1b\[[0-9;]*m//g' -e 's/\.$$//' | grep '^fx hashes')"; \
	echo "native: $$native"; echo "avr:    $$avr"; \
	test -n "$$avr" && test "$$native" = "$$avr" || { echo "test-fx-avr: the AVR and native differ" >&2; exit 1; }
TEST_STEPS += test-fx-avr

# Where the far-target IK's cycles go on the AVR (test/bench/avr_profile.*): per function,
# inclusive, over the bench's far-target calls. PROFILE_ARGS="--flat --symbol model_step".
AVR_PROFILE := $(BUILD)/bench/avr_profile
$(AVR_PROFILE): test/bench/avr_profile.cpp
	@mkdir -p $(dir $@)
	$(CXX) -std=gnu++14 -O2 -Wall -Wextra $(shell pkg-config --cflags simavr 2>/dev/null) $< -o $@ \
	  $(shell pkg-config --libs simavr 2>/dev/null || echo -lsimavr) -lelf

.PHONY: profile-kin-avr
profile-kin-avr: $(AVR_PROFILE) $(KIN_AVR_BENCH)
	@python3 test/bench/avr_profile.py --tool $(AVR_PROFILE) --elf $(KIN_AVR_BENCH) $(PROFILE_ARGS)
