// Regression tests for the fuzzers' findings (fuzz/README.md "Findings"), at the API level:
// every URDF joint cycle the urdf target found must make load_arm_model throw ConfigError
// naming the file (arm_model.hpp's contract) instead of looping; the valid URDF still loads.
// Each case runs under alarm(10): a regression shows as SIGALRM, never as a hung suite.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "dexmon/config/config.hpp"
#include "dexmon/model/arm_model.hpp"

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

#ifndef DEXMON_SOURCE_DIR
#error "DEXMON_SOURCE_DIR must be defined by fuzz/build.mk"
#endif

namespace {

std::string slurp(const std::string& path)
{
    std::ifstream f(path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

const dexmon::Config& cfg()
{
    static const dexmon::Config c = dexmon::load_config(DEXMON_SOURCE_DIR "/host/config/deepsea_arm.yaml");
    return c;
}

// The shipped URDF with one joint's <parent> line replaced (each line is unique in the file).
std::string edited(const char* parent_line, const char* replacement)
{
    std::string u = slurp(DEXMON_SOURCE_DIR "/host/config/deepsea_arm.urdf");
    const size_t at = u.find(parent_line);
    if (at == std::string::npos || u.find(parent_line, at + 1) != std::string::npos) return {};
    return u.replace(at, std::string(parent_line).size(), replacement);
}

// Writes text to a fresh temp file; returns its path.
std::string temp_urdf(const std::string& text)
{
    char path[] = "/tmp/dxm_fuzz_regression_XXXXXX.urdf";
    const int fd = mkstemps(path, 5);
    if (fd < 0) return {};
    const bool ok = write(fd, text.data(), text.size()) == ssize_t(text.size());
    close(fd);
    return ok ? path : "";
}

// Loads path; "" if it loaded, else the ConfigError message; "other: ..." for anything else.
std::string load_error(const std::string& path)
{
    alarm(10);
    std::string err;
    try {
        dexmon::load_arm_model(path, cfg());
    } catch (const dexmon::ConfigError& e) {
        err = e.what();
    } catch (const std::exception& e) {
        err = std::string("other: ") + e.what();
    }
    alarm(0);
    return err;
}

struct CycleRow {
    const char* name;
    const char* parent_line;  // "" = use file
    const char* replacement;
    const char* file;         // a committed reproducer under fuzz/findings/, or nullptr
    const char* words;        // expected in the message, besides the file name
};

// Finding 1: the cycles the urdf target produced (self-loops on link2, link3, link4 and the
// 2-cycle link3 -> link4 -> link3), and the committed reproducer. Finding 2: a cycle that
// also takes the root away, which urdfdom itself refuses.
const CycleRow kCycles[] = {
    {"self-loop on link2", "<parent link=\"link1\"/>", "<parent link=\"link2\"/>", nullptr, "cycle"},
    {"self-loop on link3", "<parent link=\"link2\"/>", "<parent link=\"link3\"/>", nullptr, "cycle"},
    {"self-loop on link4", "<parent link=\"link3\"/>", "<parent link=\"link4\"/>", nullptr, "cycle"},
    {"link3 -> link4 -> link3", "<parent link=\"link2\"/>", "<parent link=\"link4\"/>", nullptr, "cycle"},
    {"finding 1 reproducer", "", "", "fuzz/findings/urdf_self_loop_hang.urdf", "cycle"},
    {"finding 2 reproducer", "", "", "fuzz/findings/urdf_cycle_leak.urdf", "not a valid URDF"},
};

void test_fuzz_regressions_urdf_cycles_refused(void**)
{
    for (const CycleRow& row : kCycles) {
        std::string path;
        bool temp = false;
        if (row.file) {
            path = std::string(DEXMON_SOURCE_DIR "/") + row.file;
        } else {
            const std::string text = edited(row.parent_line, row.replacement);
            if (text.empty()) fail_msg("%s: %s is not one unique line of the shipped URDF", row.name, row.parent_line);
            path = temp_urdf(text);
            temp = true;
        }
        if (path.empty()) fail_msg("%s: cannot write a temp file", row.name);
        const std::string err = load_error(path);
        if (temp) std::remove(path.c_str());
        if (err.empty()) fail_msg("%s: load_arm_model accepted a joint cycle", row.name);
        if (err.rfind("other: ", 0) == 0) fail_msg("%s: not a ConfigError: %s", row.name, err.c_str());
        if (err.find(path) == std::string::npos) fail_msg("%s: message does not name %s: %s", row.name, path.c_str(), err.c_str());
        if (err.find(row.words) == std::string::npos)
            fail_msg("%s: message lacks '%s': %s", row.name, row.words, err.c_str());
    }
}

// The edit helper is not what refuses them: the untouched file, written the same way, still
// loads, with joint1's lower limit exactly as the URDF text gives it.
void test_fuzz_regressions_shipped_urdf_loads(void**)
{
    const std::string path = temp_urdf(slurp(DEXMON_SOURCE_DIR "/host/config/deepsea_arm.urdf"));
    assert_false(path.empty());
    alarm(10);
    const dexmon::ArmModel m = dexmon::load_arm_model(path, cfg());
    alarm(0);
    std::remove(path.c_str());
    assert_string_equal(m.joint_names[0].c_str(), "joint1");
    assert_string_equal(m.joint_names[5].c_str(), "joint6");
    assert_true(m.q_min_rad[0] == -0.5235987755982988);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fuzz_regressions_urdf_cycles_refused),
        cmocka_unit_test(test_fuzz_regressions_shipped_urdf_loads),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
