# HerkuleX area. Its native suite (test/native/test_herkulex/) is built by mk/native.mk like
# every other; it compiles the servo model (test/sim/models/) through model_sources.cpp.
.PHONY: test-herkulex
test-herkulex: $(BUILD)/native/test_herkulex
	$(BUILD)/native/test_herkulex --gtest_brief=1
