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
