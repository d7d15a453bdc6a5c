# The programs of host/app: the `dexmon` CLI (its table of subcommands is in dexmon_main.cpp;
# host/app/study*.cpp and host/app/alarm*.cpp join by name), `dexmond` (host/app/dexmond*.cpp),
# dexmon.yaml(5) from the schema, `make docs` and `make study`. Both programs link the host's
# one application link set, $(DEXMON_APP_LIBS) (host/build.mk).
DEXMON_CLI_SRCS := host/app/dexmon_main.cpp host/app/eval.cpp host/app/eval_args.cpp host/app/eval_forecast.cpp \
                   host/app/python_tool.cpp host/app/config_cmd.cpp host/app/calibrate.cpp host/app/report.cpp \
                   $(sort $(wildcard host/app/study*.cpp host/app/alarm*.cpp))
DEXMON_CLI      := $(OUT)/bin/dexmon
DEXMOND_SRCS    := $(sort $(wildcard host/app/dexmond*.cpp))
DEXMOND         := $(OUT)/bin/dexmond
ALL_BINS        += $(DEXMON_CLI) $(DEXMOND)
TEST_DEPS       += $(DEXMOND)

$(DEXMON_CLI): $(call obj,$(DEXMON_CLI_SRCS)) $(DEXMON_APP_LIBS)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(DEXMON_APP_LDLIBS)
$(call obj,$(filter host/app/alarm%,$(DEXMON_CLI_SRCS))): CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'

$(DEXMOND): $(call obj,$(DEXMOND_SRCS)) $(DEXMON_APP_LIBS)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(DEXMON_APP_LDLIBS)

# dexmon.yaml(5) is the schema's (dexmon config --describe --man); `make docs` rewrites the
# READMEs' generated parts from it (tools/update_docs.sh; tests/py/test_config_schema.py).
DEXMON_MAN_YAML := $(OUT)/man/dexmon.yaml.5
$(DEXMON_MAN_YAML): $(DEXMON_CLI)
	@mkdir -p $(@D)
	$(DEXMON_CLI) config --describe --man > $@
ALL_BINS += $(DEXMON_MAN_YAML)
.PHONY: docs
docs: $(DEXMON_CLI)
	tools/update_docs.sh $(DEXMON_CLI)

# make study: the default oil study of the paper's section 4 into build/study/ (tables + PNGs).
STUDY_OUT := $(BUILD)/study
.PHONY: study
study: $(DEXMON_CLI)
	DEXMON_PYTHON=$(abspath $(PYTHON)) $(DEXMON_CLI) study --oils hydraulic_22,hydraulic_10,synthetic \
	  --pressure 0:115:5 --postures q_typ --out $(STUDY_OUT)
