# The Mega 2560 kernel with Debian's avr-gcc and Arduino AVR core; platformio.ini's
# megaatmega2560 env describes the same sources and flags.
ARDUINO_AVR := /usr/share/arduino/hardware/arduino/avr
AVR_CXX := avr-g++
AVR_CC := avr-gcc
AVR_MCU_FLAGS := -mmcu=atmega2560 -DF_CPU=16000000L -DARDUINO=10819 -DARDUINO_AVR_MEGA2560 -DARDUINO_ARCH_AVR
AVR_COMMON := $(AVR_MCU_FLAGS) -Os -g -ffunction-sections -fdata-sections -flto -fno-fat-lto-objects \
  -I$(ARDUINO_AVR)/cores/arduino -I$(ARDUINO_AVR)/variants/mega -I$(ARDUINO_AVR)/libraries/EEPROM/src
# Our code: warnings on, and `make firmware` fails on any of them.
KERNEL_FLAGS := -std=gnu++14 -fno-exceptions -fno-threadsafe-statics -fpermissive -Wall -Wextra -Werror \
  -Wno-unused-parameter -Ifirmware/mega-kernel/src
CORE_CXXFLAGS := -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -fpermissive -w
FW_BUILD := $(BUILD)/mega-kernel
KERNEL_SRCS := $(shell find firmware/mega-kernel/src -name '*.cpp' -not -path '*/board/native/*' | sort)
# String is unused (its double constructor does not build on gcc 5); HardwareSerial is
# replaced by board/avr/uart_avr.cpp (our own rings and receive interrupts, which pick out
# the real-time bytes), so its ISRs must not be linked.
CORE_CPP := $(filter-out %/WString.cpp %/HardwareSerial.cpp %/HardwareSerial0.cpp %/HardwareSerial1.cpp \
  %/HardwareSerial2.cpp %/HardwareSerial3.cpp,$(wildcard $(ARDUINO_AVR)/cores/arduino/*.cpp))
CORE_C := $(wildcard $(ARDUINO_AVR)/cores/arduino/*.c)
CORE_S := $(wildcard $(ARDUINO_AVR)/cores/arduino/*.S)
KERNEL_OBJS := $(patsubst %.cpp,$(FW_BUILD)/obj/%.o,$(KERNEL_SRCS))
CORE_OBJS := $(patsubst $(ARDUINO_AVR)/cores/arduino/%,$(FW_BUILD)/core/%.o,$(CORE_CPP) $(CORE_C) $(CORE_S))

$(FW_BUILD)/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(AVR_CXX) $(AVR_COMMON) $(KERNEL_FLAGS) -MMD -MP -c $< -o $@
$(FW_BUILD)/core/%.cpp.o: $(ARDUINO_AVR)/cores/arduino/%.cpp
	@mkdir -p $(dir $@)
	$(AVR_CXX) $(AVR_COMMON) $(CORE_CXXFLAGS) -c $< -o $@
$(FW_BUILD)/core/%.c.o: $(ARDUINO_AVR)/cores/arduino/%.c
	@mkdir -p $(dir $@)
	$(AVR_CC) $(AVR_COMMON) -std=gnu11 -w -c $< -o $@
$(FW_BUILD)/core/%.S.o: $(ARDUINO_AVR)/cores/arduino/%.S
	@mkdir -p $(dir $@)
	$(AVR_CC) $(AVR_MCU_FLAGS) -x assembler-with-cpp -c $< -o $@

# pgm_read_word (LPM) reaches the low 64 KB only: the PROGMEM data (the kinematics tables,
# the strings) ends at __ctors_start, which must stay below it, or table reads return garbage.
$(FW_BUILD)/firmware.elf: $(KERNEL_OBJS) $(CORE_OBJS)
	$(AVR_CXX) $(AVR_MCU_FLAGS) -Os -flto -fuse-linker-plugin -Wl,--gc-sections $(KERNEL_OBJS) $(CORE_OBJS) -lm -o $@
	@end=$$(avr-nm $@ | awk '$$3 == "__ctors_start" {print $$1}'); \
	  if [ -z "$$end" ] || [ $$((16#$$end)) -gt 65535 ]; then \
	    echo "firmware: PROGMEM data ends at 0x$$end, beyond the 64 KB pgm_read_word reaches" >&2; \
	    rm -f $@; exit 1; fi
$(FW_BUILD)/firmware.hex: $(FW_BUILD)/firmware.elf
	avr-objcopy -O ihex -R .eeprom $< $@

.PHONY: firmware
firmware: $(FW_BUILD)/firmware.hex
	@avr-size -A $(FW_BUILD)/firmware.elf | awk '/^\.text|^\.data|^\.bss|^\.noinit/ {s[$$1]=$$2} END { \
	  flash=s[".text"]+s[".data"]; ram=s[".data"]+s[".bss"]+s[".noinit"]; \
	  printf "firmware: flash %d of 253952 bytes (%.1f%%), static RAM %d of 8192 bytes (%.1f%%)\n", \
	  flash, 100*flash/253952, ram, 100*ram/8192 }'
TEST_STEPS += firmware
-include $(shell find $(FW_BUILD) -name '*.d' 2>/dev/null)
# docs/protocol.{md,json} come from the kernel's command table (checked by check-generated).
GENERATORS += tools/gen_protocol.py
# The kernel's end-to-end native suite drives the herkulex area's servo models on its bus.
KERNEL_TEST_MODEL_OBJS := $(patsubst %.cpp,$(NATIVE_OBJ)/%.o,$(sort $(wildcard test/sim/models/herkulex_*.cpp)))
$(BUILD)/native/test_protocol_kernel: $(KERNEL_TEST_MODEL_OBJS)
