// Running one of dexmon's Python helpers (plots with matplotlib) from the CLI: finds the
// script and its data beside the install or in the source tree, and the python to run it with.
#pragma once
#include <string>
#include <vector>

namespace dexmon {

// Where a file of dexmon's shared data is (scripts, lcm-gen's Python types, the paper's table),
// one rule for all: $DEXMON_SHARE/NAME when DEXMON_SHARE is set (nothing else then); else
// <bindir>/../share/dexmon/NAME (an installed tree: /usr/bin/dexmon, /usr/share/dexmon/); else
// <bindir>/TREE (the source tree's build: bin is build/default/bin). "" when it is not there.
std::string find_share(const std::string& name, const std::string& tree);

// Runs `python SCRIPT ARGS...` and waits; returns its exit status (the script prints its own
// errors), or 1 when it could not run or died of a signal (said on stderr, prefixed with
// `who`). SCRIPT: find_share(script, "../../../tools/" + script). python: `python` if not
// empty, else $DEXMON_PYTHON, else the build's venv (source tree), else /usr/bin/python3.
int run_python_tool(const char* who, const std::string& script, const std::string& python,
                    const std::vector<std::string>& args);

} // namespace dexmon
