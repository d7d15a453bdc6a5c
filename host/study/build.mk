# `dexmon study` (host/app/study*.cpp, linked into the CLI by host/build.mk's wildcard) and
# `make study`: the default oil study of the paper's section 4 into build/study/ (tables + PNGs).
STUDY_OUT := $(BUILD)/study
$(call obj,host/app/study.cpp): CPPFLAGS += -DDEXMON_CONFIG_DEFAULT='"$(DEXMON_CONFIG_DEFAULT)"'

.PHONY: study
study: $(DEXMON_CLI) | $(DEPS_STAMP)
	DEXMON_PYTHON=$(abspath $(PYTHON)) $(DEXMON_CLI) study --oils hydraulic_22,hydraulic_10,synthetic \
	  --pressure 0:115:5 --postures q_typ --out $(STUDY_OUT)
