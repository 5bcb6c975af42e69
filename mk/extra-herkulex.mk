# HerkuleX area: the servo model (test/sim/models/, host-only C++) is not a portable firmware
# source, so the native suite that drives it links its objects explicitly.
HX_MODEL_SRCS := $(sort $(wildcard test/sim/models/herkulex_*.cpp))
HX_MODEL_OBJS := $(patsubst %.cpp,$(NATIVE_OBJ)/%.o,$(HX_MODEL_SRCS))
$(BUILD)/native/test_herkulex: $(HX_MODEL_OBJS)

.PHONY: test-herkulex
test-herkulex: $(BUILD)/native/test_herkulex
	$(BUILD)/native/test_herkulex --gtest_brief=1
