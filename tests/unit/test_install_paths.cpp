// install_paths: the default configuration for an executable installed under /usr, /usr/local,
// an /opt prefix and a DESTDIR, and in a source tree's build (a table); installed() on a real
// tree in a temporary directory; bin_dir() against realpath(3) of this test's own argv[0].
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

#include "dexmon/config/install_paths.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

namespace install = dexmon::install;

namespace {

std::string g_argv0;

struct Row {
    const char* bin_dir;
    bool installed;
    const char* config;
};

const Row kRows[] = {
    {"/usr/bin", true, "/etc/dexmon/dexmon.yaml"},
    {"/usr/local/bin", true, "/usr/local/etc/dexmon/dexmon.yaml"},
    {"/opt/dexmon/bin", true, "/opt/dexmon/etc/dexmon/dexmon.yaml"},
    {"/tmp/stage/usr/bin", true, "/tmp/stage/etc/dexmon/dexmon.yaml"},
    {"/tmp/stage/usr/local/bin", true, "/tmp/stage/usr/local/etc/dexmon/dexmon.yaml"},
    {"/home/me/usrx/bin", true, "/home/me/usrx/etc/dexmon/dexmon.yaml"},
    {"/home/me/dexmon/build/default/bin", false, "/home/me/dexmon/host/config/deepsea_arm.yaml"},
    {"/home/me/dexmon/build/san/bin", false, "/home/me/dexmon/host/config/deepsea_arm.yaml"},
};

void test_install_paths_table(void**)
{
    for (const Row& r : kRows) {
        const std::string got = install::config_path(r.bin_dir, r.installed);
        if (got != r.config)
            fail_msg("%s (installed %d): %s, expected %s", r.bin_dir, r.installed, got.c_str(), r.config);
    }
}

void test_install_paths_installed(void**)
{
    char tmpl[] = "/tmp/test_install_paths.XXXXXX";
    assert_non_null(mkdtemp(tmpl));
    const std::string d = tmpl;
    assert_int_equal(mkdir((d + "/usr").c_str(), 0755), 0);
    assert_int_equal(mkdir((d + "/usr/bin").c_str(), 0755), 0);
    assert_false(install::installed(d + "/usr/bin"));
    assert_int_equal(mkdir((d + "/usr/share").c_str(), 0755), 0);
    assert_false(install::installed(d + "/usr/bin"));
    const std::string share = d + "/usr/share/dexmon";
    FILE* f = fopen(share.c_str(), "w"); // a file of that name is no installation
    assert_non_null(f);
    fclose(f);
    assert_false(install::installed(d + "/usr/bin"));
    assert_int_equal(unlink(share.c_str()), 0);
    assert_int_equal(mkdir(share.c_str(), 0755), 0);
    assert_true(install::installed(d + "/usr/bin"));
    for (const char* p : {"/usr/share/dexmon", "/usr/share", "/usr/bin", "/usr", ""})
        assert_int_equal(rmdir((d + p).c_str()), 0);
}

void test_install_paths_bin_dir(void**)
{
    char real[PATH_MAX];
    assert_non_null(realpath(g_argv0.c_str(), real));
    std::string dir = real;
    dir = dir.substr(0, dir.find_last_of('/'));
    assert_string_equal(install::bin_dir().c_str(), dir.c_str());
    // this test runs from the build tree: the tree's YAML, which exists
    assert_false(install::installed(dir));
    struct stat st {};
    assert_int_equal(stat(install::default_config().c_str(), &st), 0);
}

} // namespace

int main(int, char** argv)
{
    g_argv0 = argv[0];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_install_paths_table),
        cmocka_unit_test(test_install_paths_installed),
        cmocka_unit_test(test_install_paths_bin_dir),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
