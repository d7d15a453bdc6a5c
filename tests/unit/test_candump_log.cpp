/* Unit test of the candump -l parser (table of good and bad lines) and of the replay
 * source: exact frame and malformed-line counts on tests/data/bad_logs, .gz alike, pacing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include <linux/can/error.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "dexmon/can/candump_log.hpp"
#include "dexmon/can/log_guess.hpp"
#include "dexmon/can/log_reader.hpp"

using dexmon::can::Frame;
using dexmon::can::FrameFormat;
using dexmon::can::LineKind;

namespace {

struct LineCase {
    const char* line;
    LineKind kind;
    uint32_t id;
    uint8_t dlc;
    const char* data_hex; // expected bytes, as hex
    int64_t rx_us;
    bool is_error;
    bool is_extended;
    FrameFormat format;
};

constexpr FrameFormat CL = FrameFormat::CLASSIC, RM = FrameFormat::REMOTE, FD = FrameFormat::FD, XL = FrameFormat::XL;
const std::string kIface64(64, 'i');
const std::string kLine64 = "(1.5) " + kIface64 + " 123#00", kLine65 = "(1.5) " + kIface64 + "j 123#00";
// An FD frame of 64 bytes 00..3F (python-can's test_CanFdMessage.blf) and a CAN XL frame of
// 2048 bytes, each its first 8 in the frame; one byte more is too many.
std::string hex_bytes(int n)
{
    std::string h;
    char b[3];
    for (int i = 0; i < n; ++i) {
        std::snprintf(b, sizeof b, "%02X", i & 0xFF);
        h += b;
    }
    return h;
}
const std::string kFd64 = "(2459565876.494607) can4368 4444444##3" + hex_bytes(64) + " R";
const std::string kFd65 = "(2459565876.494607) can4368 4444444##3" + hex_bytes(65) + " R";
const std::string kXl2048 = "(1.5) can0 00123#80:00:00000000#" + hex_bytes(2048);
const std::string kXl2049 = "(1.5) can0 00123#80:00:00000000#" + hex_bytes(2049);

const LineCase kLines[] = {
    {"(1702460000.123456) can0 181#A0B1C2D3E4F5A607", LineKind::FRAME, 0x181, 8, "A0B1C2D3E4F5A607", 1702460000123456,
     false, false, CL},
    {"(1702460000.123456) can0 080#01", LineKind::FRAME, 0x080, 1, "01", 1702460000123456, false, false, CL},
    {"(1702460000.000001) vcan0 7FF#", LineKind::FRAME, 0x7FF, 0, "", 1702460000000001, false, false, CL},
    {"(1.5) vcan0 701#05", LineKind::FRAME, 0x701, 1, "05", 1500000, false, false, CL},
    {"(0.123456789) x 190#a0860100f811076f", LineKind::FRAME, 0x190, 8, "A0860100F811076F", 123456, false, false, CL},
    {"  (1702460000.100000) can0 080#0A \r\n", LineKind::FRAME, 0x080, 1, "0A", 1702460000100000, false, false, CL},
    {"(1702460000.100000) can0 20000040#0000000000000000", LineKind::FRAME, CAN_ERR_BUSOFF, 8, "0000000000000000",
     1702460000100000, true, false, CL},
    {"(1702460000.100000) can0 20000004#0010000000000000", LineKind::FRAME, CAN_ERR_CRTL, 8, "0010000000000000",
     1702460000100000, true, false, CL},
    {"(1702460000.100000) can0 12345678#00", LineKind::FRAME, 0x12345678, 1, "00", 1702460000100000, false, true, CL},
    // python-can's shapes: the direction, 29-bit ids of 4..7 digits, remote frames, FD
    {"(2459565876.494607) can4368 4444444#5566778899AABBCC R", LineKind::FRAME, 0x4444444, 8, "5566778899AABBCC",
     2459565876494607, false, true, CL},
    {"(3.098426) can0 18EBFF00#01A00FA6603BD140 T", LineKind::FRAME, 0x18EBFF00, 8, "01A00FA6603BD140", 3098426, false,
     true, CL},
    {"(1.5) can0 1810#00", LineKind::FRAME, 0x1810, 1, "00", 1500000, false, true, CL},
    {"(1.5) can0 0181#00", LineKind::FRAME, 0x181, 1, "00", 1500000, false, true, CL},
    {"(1.5) can0 FFFFFFF#", LineKind::FRAME, 0xFFFFFFF, 0, "", 1500000, false, true, CL},
    {"(1702460000.123456) can0 080#02 R", LineKind::FRAME, 0x080, 1, "02", 1702460000123456, false, false, CL},
    {"(1702460000.123456) can0 080#02 t", LineKind::FRAME, 0x080, 1, "02", 1702460000123456, false, false, CL},
    {"(1702460000.123456) can0 080#02 \t T \r", LineKind::FRAME, 0x080, 1, "02", 1702460000123456, false, false, CL},
    {"(1.5) can0 7FF# R", LineKind::FRAME, 0x7FF, 0, "", 1500000, false, false, CL},
    {"(2.510001) can1 100#R T", LineKind::FRAME, 0x100, 0, "", 2510001, false, false, RM},
    {"(2.510001) can1 100#r", LineKind::FRAME, 0x100, 0, "", 2510001, false, false, RM},
    {"(1.5) can0 100#R8", LineKind::FRAME, 0x100, 8, "", 1500000, false, false, RM},
    {"(1.5) can0 100#R0", LineKind::FRAME, 0x100, 0, "", 1500000, false, false, RM},
    {"(1.5) can0 100#R3 R", LineKind::FRAME, 0x100, 3, "", 1500000, false, false, RM},
    {"(1.5) can0 100#R8_F", LineKind::FRAME, 0x100, 8, "", 1500000, false, false, RM},
    {"(30.300981) can2 00050005#R T", LineKind::FRAME, 0x50005, 0, "", 30300981, false, true, RM},
    {"(30.005021) can0 300##111C2030405060708 R", LineKind::FRAME, 0x300, 8, "11C2030405060708", 30005021, false, false,
     FD},
    {"(30.005041) can1 1C4D80A7##212C2030405060708 T", LineKind::FRAME, 0x1C4D80A7, 8, "12C2030405060708", 30005041,
     false, true, FD},
    {kFd64.c_str(), LineKind::FRAME, 0x4444444, 8, "0001020304050607", 2459565876494607, false, true, FD},
    {"(1.5) can0 123##0", LineKind::FRAME, 0x123, 0, "", 1500000, false, false, FD},
    {"(1.5) can0 123##fa1b2", LineKind::FRAME, 0x123, 2, "A1B2", 1500000, false, false, FD},
    {"(30.806898) can4 20000080##0", LineKind::FRAME, CAN_ERR_BUSERROR, 0, "", 30806898, true, false, FD},
    {"(2.501000) can0 20000080#", LineKind::FRAME, CAN_ERR_BUSERROR, 0, "", 2501000, true, false, CL},
    {"(1594172461.968006) vcan0 20000080#0000000000000000 R", LineKind::FRAME, CAN_ERR_BUSERROR, 8, "0000000000000000",
     1594172461968006, true, false, CL},
    // can-utils' raw DLC after 8 bytes, CAN XL, padded interfaces, tabs (python-can and canplayer
    // split at any blank), candump's DROPCOUNT notes
    {"(1.5) can0 181#A0B1C2D3E4F5A607_9", LineKind::FRAME, 0x181, 8, "A0B1C2D3E4F5A607", 1500000, false, false, CL},
    {"(1.5) can0 181#A0B1C2D3E4F5A607_f R", LineKind::FRAME, 0x181, 8, "A0B1C2D3E4F5A607", 1500000, false, false, CL},
    {"(1.5) can0 42123#80:05:0000ABCD#11223344", LineKind::FRAME, 0x123, 4, "11223344", 1500000, false, false, XL},
    {"(1.5) can0 007FF#80:00:00000000#", LineKind::FRAME, 0x7FF, 0, "", 1500000, false, false, XL},
    {kXl2048.c_str(), LineKind::FRAME, 0x123, 8, "0001020304050607", 1500000, false, false, XL},
    {"(1702460000.123456)   vcan0 080#01", LineKind::FRAME, 0x080, 1, "01", 1702460000123456, false, false, CL},
    {"(1702460000.123456)\tcan0\t080#01", LineKind::FRAME, 0x080, 1, "01", 1702460000123456, false, false, CL},
    {"(1702460000.123456) averyveryverylongiface 080#01", LineKind::FRAME, 0x080, 1, "01", 1702460000123456, false,
     false, CL},
    {kLine64.c_str(), LineKind::FRAME, 0x123, 1, "00", 1500000, false, false, CL},
    {"DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)", LineKind::IGNORED, 0, 0, "", 0, false, false,
     CL},
    {"", LineKind::IGNORED, 0, 0, "", 0, false, false, CL},
    {"   \t\r\n", LineKind::IGNORED, 0, 0, "", 0, false, false, CL},
    // malformed
    {"(1702460000.0021", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#A0B1C2", LineKind::FRAME, 0x181, 3, "A0B1C2", 1702460000123456, false, false, CL},
    {"(1702460000.123456) can0 181#A0B1C", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"hello world", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"1702460000.123456 can0 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000123456) can0 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(.123456) can0 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.) can0 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.1234567890) can0 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456)can0 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) 080#01", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#00G0040039302300", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#000004003930239A11", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181##100000400393023C", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#R9", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#R_9", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#R7_9", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#R8_8", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#R8_", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181#A0B1C2D3E4F5A607_8", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181##", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181##G00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181###0", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 181##0R", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {kFd65.c_str(), LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {kXl2049.c_str(), LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 00823#80:00:00000000#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 00123#80:00:0000000#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 00123#80:00:00000000", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 0123#80:00:00000000#", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 00123#8:00:00000000#", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {kLine65.c_str(), LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 12#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 123456789#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 #00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 080#02 X", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 080#02 RT", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 080#02R", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 080#02 R R", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5) can0 080#02\rR", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1.5)\rcan0 080#02", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"x DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 1)", LineKind::MALFORMED, 0, 0, "", 0, false,
     false, CL},
    {"(1702460000.123456) can0 181#0011_9", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 81#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 800#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 G80#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 080#02 extra", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
    {"(1702460000.123456) can0 C0000000#00", LineKind::MALFORMED, 0, 0, "", 0, false, false, CL},
};

void hex_to_bytes(const char* hex, uint8_t* out)
{
    for (size_t i = 0; hex[2 * i]; ++i) {
        unsigned v = 0;
        std::sscanf(hex + 2 * i, "%2x", &v);
        out[i] = uint8_t(v);
    }
}

void test_candump_log_lines(void** state)
{
    (void)state;
    for (const LineCase& c : kLines) {
        Frame f;
        f.id = 0xDEAD;
        LineKind k = dexmon::can::parse_candump_line(c.line, f);
        if (k != c.kind) fail_msg("line '%s': kind %d, want %d", c.line, int(k), int(c.kind));
        if (k != LineKind::FRAME) {
            assert_int_equal(f.id, 0xDEAD); // untouched on failure
            continue;
        }
        assert_int_equal(f.id, c.id);
        assert_int_equal(f.dlc, c.dlc);
        uint8_t want[8] = {};
        hex_to_bytes(c.data_hex, want);
        assert_memory_equal(f.data, want, 8);
        assert_true(f.rx_us == c.rx_us);
        assert_int_equal(f.is_error, c.is_error);
        assert_int_equal(f.is_extended, c.is_extended);
        if (f.format != c.format) fail_msg("line '%s': format %d, want %d", c.line, int(f.format), int(c.format));
    }
}

// The fast path for the common shape against the general parser alone: the same kind and
// frame for the lines of the table, lines of the common shape, and every one-character
// replacement (by a set of delimiters, digits, hex and non-hex letters), deletion and
// insertion of them.
void test_candump_log_fast_path_equals_general(void** state)
{
    (void)state;
    std::vector<std::string> base;
    for (const LineCase& c : kLines) base.push_back(c.line);
    for (const char* l :
         {"(1765000129.636300) can0 182#55550100FBFF22D3", "(0000000000.000000) c 000#",
          "(9999999999.999999) vcan0 7FF#0102030405060708", "(1702460000.000100) abcdefghijklmno 1ab#cd",
          "(1702460000.000100) can0 800#00", "(1702460000.000100) can0 181#0011223344556677889",
          "(1765000000.000081) can0 1C0AF001#00", "(1765000000.000081) can0 1C0AF001#0011223344556677 T",
          "(1765000000.000081) can0 20000080#00 R", "(1765000000.000081) can0 181#0011223344556677 R",
          "(1765000000.000081) can0 181# R", "(1765000000.000081) can0 181#R R"})
        base.push_back(l);
    const char subst[] = {' ', '\t', '\r', '\n', '#', '.', '(', ')', '_', ':', '0',
                          '7', '9',  'a',  'F',  'g', 'R', 'r', 'T', 'x', '\0'};
    std::vector<std::string> lines = base;
    for (const std::string& b : base) {
        if (b.size() > 200) continue; // the longest FD and XL lines: as they are
        for (size_t i = 0; i <= b.size(); ++i) {
            if (i < b.size()) {
                lines.push_back(b.substr(0, i) + b.substr(i + 1));
                for (char c : subst) lines.push_back(b.substr(0, i) + c + b.substr(i + 1));
            }
            for (char c : subst) lines.push_back(b.substr(0, i) + c + b.substr(i));
        }
    }
    size_t frames = 0;
    for (const std::string& l : lines) {
        Frame a, b;
        a.id = b.id = 0xDEAD;
        const LineKind ka = dexmon::can::parse_candump_line(l, a), kb = dexmon::can::parse_candump_line_general(l, b);
        if (ka != kb) fail_msg("line '%s': kind %d with the fast path, %d without", l.c_str(), int(ka), int(kb));
        if (a.id != b.id || a.dlc != b.dlc || std::memcmp(a.data, b.data, 8) != 0 || a.rx_us != b.rx_us ||
            a.is_error != b.is_error || a.is_extended != b.is_extended || a.format != b.format)
            fail_msg("line '%s': another frame with the fast path", l.c_str());
        frames += ka == LineKind::FRAME;
    }
    if (frames < 1000 || frames == lines.size()) fail_msg("%zu of %zu lines are frames", frames, lines.size());
}

void test_candump_log_oversized_line(void** state)
{
    (void)state;
    std::string ok = "(1702460000.123456) can0 181#A0B1C2D3E4F5A607";
    Frame f;
    assert_int_equal(
        int(dexmon::can::parse_candump_line(ok + std::string(dexmon::can::kMaxLineChars - ok.size(), ' '), f)),
        int(LineKind::FRAME));
    assert_int_equal(
        int(dexmon::can::parse_candump_line(ok + std::string(dexmon::can::kMaxLineChars - ok.size() + 1, ' '), f)),
        int(LineKind::MALFORMED));
}

// The file tests/data/bad_logs/mixed.log (and its .gz) holds 8 frames (4 data frames, an FD
// frame, 2 remote frames, a 29-bit id of 4 digits), 1 blank line and 10 malformed lines
// (truncated, garbage, 116 bytes, bad hex, 9 bytes, odd hex, id > 0x7FF, trailing text, no
// interface, binary bytes with a NUL); the last line has no newline.
void check_mixed(const char* path)
{
    dexmon::can::ReplayOptions opt;
    opt.fast = true;
    auto src = dexmon::can::open_candump_log(path, opt);
    assert_string_equal(src->name().c_str(), (std::string("replay:") + path).c_str());
    std::vector<Frame> got;
    Frame buf[3];
    for (int guard = 0; guard < 100 && !src->stats().at_end; ++guard) {
        size_t n = src->next_batch(buf, 3, 10);
        got.insert(got.end(), buf, buf + n);
        if (n && !src->stats().at_end) assert_true(src->now_us() == buf[n - 1].rx_us); // fast: time = last frame
        if (n && src->stats().at_end) assert_true(src->now_us() >= buf[n - 1].rx_us);  // then the wall clock runs on
    }
    assert_true(src->stats().at_end);
    assert_int_equal(got.size(), 8);
    assert_int_equal(src->stats().frames_read, 8);
    assert_int_equal(src->stats().malformed_lines, 10);
    const uint32_t ids[8] = {0x080, 0x181, 0x181, 0x181, 0x181, 0x1810, CAN_ERR_BUSOFF, 0x080};
    const FrameFormat formats[8] = {CL, CL, FD, RM, RM, CL, CL, CL};
    const uint8_t dlcs[8] = {1, 8, 8, 0, 8, 1, 8, 1};
    const int64_t ts[8] = {1702460000000000, 1702460000000150, 1702460000006000, 1702460000007000,
                           1702460000008000, 1702460000010000, 1702460000013000, 1702460000016000};
    for (size_t i = 0; i < 8; ++i) {
        assert_int_equal(got[i].id, ids[i]);
        assert_int_equal(int(got[i].format), int(formats[i]));
        assert_int_equal(got[i].dlc, dlcs[i]);
        assert_true(got[i].rx_us == ts[i]);
        assert_int_equal(got[i].is_extended, i == 5);
        assert_int_equal(got[i].is_error, i == 6);
    }
    assert_int_equal(got[7].data[0], 4);
}

void test_candump_log_bad_log_counts(void** state)
{
    (void)state;
    check_mixed("tests/data/bad_logs/mixed.log");
    check_mixed("tests/data/bad_logs/mixed.log.gz");
}

void test_candump_log_missing_file(void** state)
{
    (void)state;
    try {
        dexmon::can::open_candump_log("tests/data/bad_logs/no_such_file.log", {});
        fail_msg("no exception");
    } catch (const std::exception& e) {
        assert_non_null(std::strstr(e.what(), "no_such_file.log"));
    }
}

double mono_s()
{
    timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// 51 SYNC frames 10 ms apart (0.5 s of log): at --speed 5 the replay takes 0.1 s of wall
// time, and now_us() never runs ahead of a frame not yet delivered; --fast takes ~0.
void test_candump_log_pacing(void** state)
{
    (void)state;
    char path[] = "/tmp/test_candump_log_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE* f = fdopen(fd, "w");
    for (int i = 0; i <= 50; ++i) std::fprintf(f, "(1000.%06d) vcan0 080#%02X\n", i * 10000, i % 240 + 1);
    std::fclose(f);
    struct Case {
        bool fast;
        double speed, min_s, max_s;
    } cases[] = {{false, 5.0, 0.095, 0.25}, {true, 1.0, 0.0, 0.05}};
    for (const Case& c : cases) {
        dexmon::can::ReplayOptions opt;
        opt.fast = c.fast;
        opt.speed = c.speed;
        auto src = dexmon::can::open_candump_log(path, opt);
        Frame buf[8];
        size_t total = 0;
        int64_t last = 0;
        double t0 = mono_s();
        while (!src->stats().at_end) {
            size_t n = src->next_batch(buf, 8, 5);
            for (size_t i = 0; i < n; ++i) {
                assert_true(buf[i].rx_us >= last);
                last = buf[i].rx_us;
            }
            total += n;
            int64_t now = src->now_us();
            assert_true(now >= last);
            if (!src->stats().at_end) assert_true(now <= 1000000000 + int64_t(total) * 10000);
        }
        double dt = mono_s() - t0;
        assert_int_equal(total, 51);
        if (dt < c.min_s || dt > c.max_s)
            fail_msg("speed %g fast %d: %g s, want %g..%g", c.speed, c.fast, dt, c.min_s, c.max_s);
    }
    unlink(path);
}

// A log written to a temporary file, replayed fast to its end: the frames, the source's stats.
struct Replayed {
    std::vector<Frame> frames;
    dexmon::can::SourceStats stats;
};
Replayed replay_text(const std::string& text)
{
    char path[] = "/tmp/test_candump_log_XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_true(write(fd, text.data(), text.size()) == ssize_t(text.size()));
    close(fd);
    dexmon::can::ReplayOptions opt;
    opt.fast = true;
    Replayed r;
    {
        auto src = dexmon::can::open_candump_log(path, opt);
        Frame buf[64];
        for (int guard = 0; guard < 10000 && !src->stats().at_end; ++guard) {
            const size_t n = src->next_batch(buf, 64, 10);
            r.frames.insert(r.frames.end(), buf, buf + n);
        }
        r.stats = src->stats();
    }
    unlink(path);
    assert_true(r.stats.at_end);
    return r;
}

std::string lines_of(const char* line, int n)
{
    std::string s;
    for (int i = 0; i < n; ++i) s += std::string(line) + "\n";
    return s;
}

// The rule of log_reader.hpp: no frame in the first 100 failing lines, or a whole log of
// failing lines, is not a candump log (read_errors 1, the replay ends there); fewer before a
// frame are malformed lines of a log; an empty or blank log is a log without frames.
void test_candump_log_not_candump(void** state)
{
    (void)state;
    const std::string good = "(1765000000.000100) can0 080#01\n(1765000000.000200) can0 080#02\n";
    struct Case {
        std::string text;
        size_t frames;
        int64_t malformed, read_errors;
    } cases[] = {
        {lines_of("not a log", 150) + good, 0, 100, 1},
        {lines_of("not a log", 5), 0, 5, 1},
        {lines_of("not a log", 99) + good + lines_of("x", 200), 2, 299, 0},
        {lines_of("", 50) + lines_of("DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 1)", 3), 0, 0, 0},
        {"", 0, 0, 0},
    };
    for (const Case& c : cases) {
        const Replayed r = replay_text(c.text);
        if (r.frames.size() != c.frames || r.stats.malformed_lines != c.malformed ||
            r.stats.read_errors != c.read_errors)
            fail_msg("%zu bytes: %zu frames, %lld malformed, %lld read errors; want %zu, %lld, %lld", c.text.size(),
                     r.frames.size(), (long long)r.stats.malformed_lines, (long long)r.stats.read_errors, c.frames,
                     (long long)c.malformed, (long long)c.read_errors);
    }
}

void test_candump_log_guess(void** state)
{
    (void)state;
    using namespace std::string_view_literals;
    const struct {
        std::string_view head;
        const char* what;
    } cases[] = {
        {"\xFD"
         "7zXZ\0\0\x04\xE6\xD6\xB4\x46"sv,
         "xz-compressed data"},
        {"BZh91AY&SY"sv, "bzip2-compressed data"},
        {"\x28\xB5\x2F\xFD\x04\x58"sv, "zstd-compressed data"},
        {"LOGG\x90\0\0\0"sv, "a Vector BLF log"},
        {"\xED\xA1\xDA\x01\0\0\0\0"sv, "an LCM event log"},
        {"SQLite format 3\0\x10\0"sv, "an SQLite database (python-can's .db logs are)"},
        {"\x7F"
         "ELF\x02\x01\x01"sv,
         "an executable (ELF)"},
        {"date Sam Sep 30 15:06:13.191 2017\nbase hex  timestamps absolute\n"sv, "a Vector ASC log"},
        {";$FILEVERSION=2.1\n;$STARTTIME=43008.92\n"sv, "a PEAK TRC log"},
        {";##########\n; C:\\TraceFile.trc\n"sv, "a PEAK TRC log"},
        {"timestamp,arbitration_id,extended,remote,error,dlc,data\n"sv, "a python-can CSV log"},
        {"  can0  181   [8]  00 00 04 00 39 30 23 C9\n"sv, "candump's screen output"},
        {" (1702460000.123456)  can0  181   [8]  00 00 04 00 39 30 23 C9\n"sv, "candump's screen output"},
        {"time\tid\tdata\n1.0\t181\t0011\n"sv, "tab-separated text"},
        {"time,id,data\n1.0,181,0011\n"sv, "comma-separated text"},
        {"hello world\n"sv, "text of another format"},
        {"\x01\x02\x03\0binary"sv, "binary data"},
    };
    for (const auto& c : cases) {
        const dexmon::can::LogGuess g = dexmon::can::guess_log_format(c.head);
        if (std::strcmp(g.what, c.what) != 0)
            fail_msg("'%.*s': %s, want %s", int(c.head.size()), c.head.data(), g.what, c.what);
    }
}

// "-": stdin as a pipe left open and idle. The frames it gave come out without its end; the
// source is then destroyed at once (the reader's wait for input is interrupted).
void test_candump_log_stdin_idle(void** state)
{
    (void)state;
    int p[2];
    assert_int_equal(pipe(p), 0);
    const int saved = dup(0);
    assert_true(saved >= 0 && dup2(p[0], 0) == 0);
    close(p[0]);
    alarm(60); // a hang is a failure
    const std::string text = lines_of("(1765000000.000100) can0 080#01", 10);
    assert_true(write(p[1], text.data(), text.size()) == ssize_t(text.size()));
    {
        dexmon::can::ReplayOptions opt;
        opt.fast = true;
        auto src = dexmon::can::open_candump_log("-", opt);
        Frame buf[64];
        size_t got = 0;
        for (int guard = 0; guard < 1000 && got < 10; ++guard) got += src->next_batch(buf, 64, 10);
        assert_int_equal(got, 10);
        assert_false(src->stats().at_end);
    } // the pipe still open: the reader waits in poll
    alarm(0);
    close(p[1]);
    dup2(saved, 0);
    close(saved);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_candump_log_lines),          cmocka_unit_test(test_candump_log_fast_path_equals_general),
        cmocka_unit_test(test_candump_log_oversized_line), cmocka_unit_test(test_candump_log_bad_log_counts),
        cmocka_unit_test(test_candump_log_missing_file),   cmocka_unit_test(test_candump_log_pacing),
        cmocka_unit_test(test_candump_log_not_candump),    cmocka_unit_test(test_candump_log_guess),
        cmocka_unit_test(test_candump_log_stdin_idle),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
