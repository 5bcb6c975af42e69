# Native GoogleTest suites: every test/native/test_*/ folder becomes build/native/test_*,
# linked with all portable firmware sources (the same float code the AVR runs).
NATIVE_CXX ?= g++
NATIVE_CXXFLAGS := -std=gnu++14 -O2 -g -Wall -Wextra -Wno-unused-parameter \
  -Ifirmware/mega-kernel/src -Ifirmware/d1-service/src -DREDARM_NATIVE=1
PORTABLE_SRCS := $(shell find firmware/mega-kernel/src firmware/d1-service/src/core \
  -name '*.cpp' -not -path '*/board/avr/*' -not -name main.cpp 2>/dev/null | sort)
NATIVE_OBJ := $(BUILD)/native/obj
PORTABLE_OBJS := $(patsubst %.cpp,$(NATIVE_OBJ)/%.o,$(PORTABLE_SRCS))
NATIVE_SUITES := $(notdir $(wildcard test/native/test_*))
NATIVE_BINS := $(addprefix $(BUILD)/native/,$(NATIVE_SUITES))

$(NATIVE_OBJ)/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(NATIVE_CXX) $(NATIVE_CXXFLAGS) -MMD -MP -c $< -o $@

define native_suite
$(BUILD)/native/$(1): $(patsubst %.cpp,$(NATIVE_OBJ)/%.o,$(wildcard test/native/$(1)/*.cpp)) $(PORTABLE_OBJS)
	@mkdir -p $$(dir $$@)
	$(NATIVE_CXX) $$^ -o $$@ -lgtest -lgtest_main -pthread
endef
$(foreach s,$(NATIVE_SUITES),$(eval $(call native_suite,$(s))))

.PHONY: native-build native-test
native-build: $(NATIVE_BINS)
native-test: native-build
	@set -e; for t in $(NATIVE_BINS); do echo "== $$t"; (cd $(ROOT) && $$t --gtest_brief=1); done
TEST_STEPS += native-test
-include $(shell find $(NATIVE_OBJ) -name '*.d' 2>/dev/null)
