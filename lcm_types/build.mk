# LCM message types: lcm-gen -> C (static lib), C++ (headers), Python (with the .lcm files
# beside it), Java (jar for lcm-spy).
LCM_SRC    := $(sort $(wildcard lcm_types/dexmon/*.lcm))
LCM_GEN    := $(BUILD)/lcm
LCM_STAMP  := $(LCM_GEN)/.stamp
LCM_JAR    := $(LCM_GEN)/dexmon_types.jar
LCM_C_SRCS := $(patsubst lcm_types/dexmon/%.lcm,$(LCM_GEN)/c/dexmon_%.c,$(LCM_SRC))
LCM_C_LIB  := $(OUT)/lib/libdexmon_lcm.a
LCM_CLASSPATH := /usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$(LCM_JAR)
INCLUDE_DIRS += $(LCM_GEN)/c $(LCM_GEN)/cpp
ALL_BINS     += $(LCM_C_LIB) $(LCM_JAR)
export PYTHONPATH := $(abspath $(LCM_GEN)/python)$(if $(PYTHONPATH),:$(PYTHONPATH))

$(LCM_STAMP): $(LCM_SRC) lcm_types/build.mk
	rm -rf $(LCM_GEN) && mkdir -p $(LCM_GEN)/c $(LCM_GEN)/cpp $(LCM_GEN)/python $(LCM_GEN)/java
	lcm-gen --c --c-cpath $(LCM_GEN)/c --c-hpath $(LCM_GEN)/c \
	        --cpp --cpp-std c++11 --cpp-hpath $(LCM_GEN)/cpp \
	        --python --ppath $(LCM_GEN)/python --java --jpath $(LCM_GEN)/java $(LCM_SRC)
	cp $(LCM_SRC) $(LCM_GEN)/python/dexmon/  # the layouts dexmon report decodes with (tools/lcm_columns.py)
	touch $@
# The sources are made by the stamp's recipe; their objects depend on the stamp itself (the
# generic compile rules), which make sees remade, not on the files' mtimes read before it ran.
$(LCM_C_SRCS): | $(LCM_STAMP) ;

# lcm-gen's C has unused parameters; that is its code, not ours. Its decoder of an empty array
# memcpy's zero bytes to lcm_malloc(0), a NULL, which UBSan's nonnull-attribute check stops on.
$(call obj,$(LCM_C_SRCS)): CFLAGS += -Wno-unused-parameter $(if $(SANFLAGS),-fno-sanitize=nonnull-attribute)
$(LCM_C_LIB): $(call obj,$(LCM_C_SRCS))
	@mkdir -p $(@D)
	ar rcs $@ $^

# The jar holds the types and the lcm-spy plugins of spy/ (lcm-spy finds both on its class path).
SPY_SRCS := $(sort $(wildcard spy/src/dexmon/spy/*.java))
$(LCM_JAR): $(LCM_STAMP) $(SPY_SRCS)
	rm -rf $(LCM_GEN)/classes && mkdir -p $(LCM_GEN)/classes
	javac -nowarn -encoding UTF-8 -source 8 -target 8 -cp /usr/share/java/lcm.jar -d $(LCM_GEN)/classes \
	      $$(find $(LCM_GEN)/java -name '*.java') $(SPY_SRCS)
	jar cf $@ -C $(LCM_GEN)/classes .

.PHONY: spy
# lcm-spy with the dexmon types; Debian's /usr/bin/lcm-spy passes -Xincgc, which Java 17 rejects.
spy: $(LCM_JAR)
	java -Djava.net.preferIPv4Stack=true -cp $(LCM_CLASSPATH) lcm.spy.Spy --lcm-url='$(LCM_URL)'
