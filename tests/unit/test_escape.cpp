/* Unit test of util/escape.hpp: untrusted text (an operator id, a comment, a journal's strings)
 * escaped for a log line or a terminal, row by row against the expected text. */
#include <cstddef>
#include <string>

#include "dexmon/util/escape.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace dexmon;

namespace {

// Untrusted text escaped for a log or a terminal: control bytes, ESC, DEL, bytes >= 0x80 and
// the backslash as \xNN / \\; cut at a whole escape.
void test_escape_rows(void**)
{
    const struct {
        const char* in;
        size_t cap;
        const char* want;
    } rows[] = {
        {"alice", 64, "alice"},
        {"bob\ndexmond: forged", 64, "bob\\x0adexmond: forged"},
        {"\x1b[2J", 64, "\\x1b[2J"},
        {"a\\b", 64, "a\\\\b"},
        {"\x7f\xc3\xa9", 64, "\\x7f\\xc3\\xa9"},
        {"ab\x01", 6, "ab"}, // "ab\x01" needs 6 + NUL: cut before the escape
        {"", 1, ""},
    };
    for (const auto& r : rows) {
        char out[64];
        util::escape(r.in, out, r.cap);
        assert_string_equal(out, r.want);
    }
    assert_string_equal(util::escaped("x\ty").c_str(), "x\\x09y");
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_escape_rows),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
