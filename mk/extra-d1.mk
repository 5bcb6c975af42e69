# The d1 area: the D1 mini's web data image and a compile-only check of the ESP8266 glue.
# The native GoogleTest suite test/native/test_d1_core is built by mk/native.mk like the others.

# build/d1-data/: the gzipped web UI (+ protocol.json, arm.json) that uploadfs puts on LittleFS.
.PHONY: d1-data
d1-data:
	python3 firmware/d1-service/make_data.py $(ROOT)

# No ESP8266 core on CI: compile main.cpp and src/esp/ against test/native/d1_stubs/, our
# transcription of the real libraries' signatures (see docs/architecture.md). Syntax and types
# only, nothing is linked: it catches mistakes in our glue, not differences in the real core.
D1_GLUE_SRCS := firmware/d1-service/src/main.cpp $(wildcard firmware/d1-service/src/esp/*.cpp)
.PHONY: d1-glue-check
d1-glue-check:
	@set -e; for f in $(D1_GLUE_SRCS); do \
	  $(NATIVE_CXX) -std=gnu++14 -fsyntax-only -Wall -Wextra -Werror -Wno-unused-parameter \
	    -Itest/native/d1_stubs -Ifirmware/d1-service/src $$f; done
	@echo "d1-glue-check: $(words $(D1_GLUE_SRCS)) files compile against the stub headers"
TEST_STEPS += d1-glue-check d1-data
