# Firmware (C11, no heap): protocol codecs + E2E, HAL, joint and pressure node logic.
# Host: $(OUT)/lib/libdxm_fw.a for the simulator, the tests and the host daemon.
# make firmware-arm: the same code for Cortex-M4 into build/arm/ (library, size, nm check).
FW_DIRS := firmware/protocol firmware/hal firmware/joint_node firmware/pressure_node
FW_SRCS := firmware/protocol/dxm_frames.c firmware/protocol/dxm_e2e.c \
           firmware/joint_node/dxm_joint_node.c firmware/pressure_node/dxm_pressure_node.c
FW_LIB  := $(OUT)/lib/libdxm_fw.a
FW_DBC  := firmware/protocol/dexmon.dbc
INCLUDE_DIRS += $(FW_DIRS)
ALL_BINS     += $(FW_LIB)

# sqrtf becomes one instruction (x86 sqrtss, Cortex-M4 vsqrt.f32) instead of a libm call.
$(call obj,$(FW_SRCS)): CFLAGS += -fno-math-errno
$(FW_LIB): $(call obj,$(FW_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

TEST_LIBS_test_frames        := $(FW_LIB)
TEST_LIBS_test_e2e           := $(FW_LIB)
TEST_LIBS_test_joint_node    := $(FW_LIB)
TEST_LIBS_test_pressure_node := $(FW_LIB)

# Packs every frame kind at edge and random values, prints candump lines + what it packed;
# tests/py/test_dbc.py decodes them with cantools against the DBC.
FW_PACK_TOOL := $(OUT)/bin/dxm_pack_frames
$(FW_PACK_TOOL): $(call obj,tests/py/tools/dxm_pack_frames.c) $(FW_LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
TEST_DEPS += $(FW_PACK_TOOL)

# ---- Cortex-M4 cross build ----
ARM_OUT    := $(BUILD)/arm
ARM_CC     := arm-none-eabi-gcc
ARM_AR     := arm-none-eabi-ar
ARM_CFLAGS := -std=c11 -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os \
              -Werror -Wall -Wextra -ffreestanding -fno-math-errno \
              -ffunction-sections -fdata-sections $(addprefix -I,$(FW_DIRS))
ARM_OBJS   := $(patsubst %.c,$(ARM_OUT)/obj/%.o,$(FW_SRCS))
ARM_LIB    := $(ARM_OUT)/libdxm_fw.a
ARM_CHECK  := $(ARM_OUT)/nm_check.txt
# Symbols the firmware must never reference: heap and stdio.
# (sqrt/sqrtf too: -fno-math-errno must have made them vsqrt.f32.)
ARM_FORBIDDEN := malloc|calloc|realloc|free|_malloc_r|_free_r|_sbrk|sqrtf|sqrt|$\
                 printf|sprintf|snprintf|vprintf|vsnprintf|puts|putchar|fputs|fwrite

$(ARM_OUT)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_CFLAGS) -MMD -MP -c $< -o $@
$(ARM_LIB): $(ARM_OBJS)
	rm -f $@ && $(ARM_AR) rcs $@ $^
# size table + the undefined symbols; fails when a forbidden one is referenced.
$(ARM_CHECK): $(ARM_LIB)
	arm-none-eabi-size -t $< | tee $(ARM_OUT)/size.txt
	arm-none-eabi-nm -u $< | awk 'NF == 2 {print $$2}' | sort -u > $@.u
	arm-none-eabi-nm --defined-only $< | awk 'NF == 3 {print $$3}' | sort -u > $@.d
	comm -23 $@.u $@.d > $@.undef && rm -f $@.u $@.d
	@if grep -Ex '$(ARM_FORBIDDEN)' $@.undef; then \
	    echo "firmware-arm: forbidden symbol referenced (above)" >&2; exit 1; fi
	@{ echo "external symbols referenced (none of $(ARM_FORBIDDEN)):"; cat $@.undef; } > $@
	@cat $@
.PHONY: firmware-arm
firmware-arm: $(ARM_CHECK)
TEST_DEPS += $(ARM_CHECK)
-include $(shell find $(ARM_OUT)/obj -name '*.d' 2>/dev/null)
