/* Unit test of the DBC reader and decoder (host/src/adapter): a worked DBC decoded on chosen
 * payloads (the expected values are cantools 45.1.0's decode of the same file and payloads,
 * checked by hand below), what the reader keeps of a file, the table of refused files with
 * their FILE:LINE messages, and no heap allocation in decode(). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include <unistd.h>

#include "dexmon/adapter/dbc.hpp"

using namespace dexmon::adapter;

namespace {
volatile long g_allocs = 0;
volatile bool g_counting = false;
} // namespace

void* operator new(size_t n)
{
    if (g_counting) g_allocs = g_allocs + 1;
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept
{
    if (g_counting) g_allocs = g_allocs + 1;
    return std::malloc(n ? n : 1);
}
void* operator new[](size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace {

// Drive: LE unsigned and signed (12 bits from bit 12), Motorola 16 bits from bit 39 (bytes 4-5)
// and a signed 12-bit Motorola field from bit 51 (low nibble of byte 6, byte 7). Fd (extended
// id 0x0CF004FE, 32 bytes): a 64-bit Motorola field over 9 bytes, floats, a 64-bit signed one.
// Mux: simple multiplexing, value 3 named. Ext: extended multiplexing, Sub selected by Top = 0.
const char kWorked[] = "VERSION \"\"\n"
                       "BU_: Ecu Dexmon\n"
                       "BO_ 256 Drive: 8 Ecu\n"
                       " SG_ Counter : 0|8@1+ (1,0) [0|255] \"\" Dexmon\n"
                       " SG_ Temp : 12|12@1- (0.5,-40) [-100|100] \"\xb0"
                       "C\" Dexmon\n"
                       " SG_ Speed : 39|16@0+ (0.1,0) [0|6553.5] \"rad/s\" Dexmon\n"
                       " SG_ Angle : 51|12@0- (1,0) [0|0] \"\" Dexmon\n"
                       "BO_ 2364540158 Fd: 32 Ecu\n"
                       " SG_ Wide : 3|64@0+ (3,1) [0|0] \"\" Dexmon\n"
                       " SG_ Ratio : 72|32@1- (2,0.5) [0|0] \"\" Dexmon\n"
                       " SG_ Precise : 111|64@0- (1,0) [0|0] \"\" Dexmon\n"
                       " SG_ Big : 168|64@1- (3,0.5) [0|0] \"\" Dexmon\n"
                       "BO_ 512 Mux: 2 Ecu\n"
                       " SG_ Sel M : 0|8@1+ (1,0) [0|0] \"\" Dexmon\n"
                       " SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" Dexmon\n"
                       " SG_ B m2 : 8|8@1- (1,0) [0|0] \"\" Dexmon\n"
                       "BO_ 768 Ext: 3 Ecu\n"
                       " SG_ Top M : 0|8@1+ (1,0) [0|0] \"\" Dexmon\n"
                       " SG_ Sub m0M : 8|8@1+ (1,0) [0|0] \"\" Dexmon\n"
                       " SG_ X m1 : 16|8@1+ (1,0) [0|0] \"\" Dexmon\n"
                       " SG_ Y m2 : 16|8@1+ (1,0) [0|0] \"\" Dexmon\n"
                       "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n"
                       "BA_DEF_DEF_ \"GenMsgCycleTime\" 100;\n"
                       "BA_ \"GenMsgCycleTime\" BO_ 256 20;\n"
                       "BA_ \"GenMsgCycleTime\" BO_ 512 0;\n"
                       "VAL_ 256 Counter 0 \"Zero\" 255 \"Max\" ;\n"
                       "VAL_ 512 Sel 3 \"Spare\" ;\n"
                       "SIG_VALTYPE_ 2364540158 Ratio : 1;\n"
                       "SIG_VALTYPE_ 2364540158 Precise : 2;\n"
                       "SG_MUL_VAL_ 768 Sub Top 0-0;\n"
                       "SG_MUL_VAL_ 768 X Sub 1-1;\n"
                       "SG_MUL_VAL_ 768 Y Sub 2-5;\n";

struct Want {
    const char* signal;
    bool present;
    uint64_t raw;    // DbcValue::raw: sign-extended, or the float's bits
    double physical; // NAN: a NaN
};

struct DecodeCase {
    const char* message;
    const char* hex;
    DecodeStatus status;
    Want want[4];
};

// By hand, Drive AB3C9F1234A5C3E1: Counter 0xAB; Temp = bits 12..23 = 0x9F3, -1549 as 12-bit
// two's complement, * 0.5 - 40 = -814.5; Speed = bytes 4-5 = 0x34A5 = 13477 (* 0.1 rounds up
// to 0x1.50ecccccccccdp+10); Angle = 0x3 (byte 6 low nibble), 0xE1 -> 0x3E1 = 993.
// Fd: Wide = nibble 1, bytes 23..EF, nibble 1 = 0x123456789ABCDEF1, * 3 + 1 exact then
// rounded once; Ratio = 3.5f * 2 + 0.5; Precise = 1.25 (bytes 3FF4...); the 0xFF frame gives
// Wide 2^64 - 1, a NaN Ratio, -0.0 Precise (identity keeps the sign) and INT64_MIN Big.
const DecodeCase kDecode[] = {
    {"Drive",
     "AB3C9F1234A5C3E1",
     DecodeStatus::kOk,
     {{"Counter", true, 171, 171},
      {"Temp", true, uint64_t(-1549), -814.5},
      {"Speed", true, 13477, 0x1.50ecccccccccdp+10},
      {"Angle", true, 993, 993}}},
    {"Drive",
     "FF0080FFFFFF0F80",
     DecodeStatus::kOk,
     {{"Counter", true, 255, 255},
      {"Temp", true, uint64_t(-2048), -1064},
      {"Speed", true, 65535, 6553.5},
      {"Angle", true, uint64_t(-128), -128}}},
    {"Fd",
     "0123456789ABCDEF1000006040"
     "3FF4000000000000"
     "FFFFFFFFFFFFFF7F000000",
     DecodeStatus::kOk,
     {{"Wide", true, 0x123456789ABCDEF1, 0x1.b4e81b4e81b4ep+61},
      {"Ratio", true, 0x40600000, 7.5},
      {"Precise", true, 0x3FF4000000000000, 1.25},
      {"Big", true, 0x7FFFFFFFFFFFFFFF, 0x1.8p+64}}},
    {"Fd",
     "FFFFFFFFFFFFFFFFFF0000C0FF"
     "8000000000000000"
     "0000000000000080000000",
     DecodeStatus::kOk,
     {{"Wide", true, ~uint64_t(0), 0x1.8p+65},
      {"Ratio", true, 0xFFC00000, NAN},
      {"Precise", true, 0x8000000000000000, -0.0},
      {"Big", true, 0x8000000000000000, -0x1.8p+64}}},
    {"Mux", "017F", DecodeStatus::kOk, {{"Sel", true, 1, 1}, {"A", true, 127, 127}, {"B", false, 0, 0}}},
    {"Mux", "02FF", DecodeStatus::kOk, {{"Sel", true, 2, 2}, {"A", false, 0, 0}, {"B", true, ~uint64_t(0), -1}}},
    {"Mux", "0300", DecodeStatus::kOk, {{"Sel", true, 3, 3}, {"A", false, 0, 0}, {"B", false, 0, 0}}},
    {"Mux", "0400", DecodeStatus::kUnknownMultiplexerValue, {{"Sel", true, 4, 4}, {"A", false, 0, 0}}},
    {"Mux", "01", DecodeStatus::kShortFrame, {{"Sel", false, 0, 0}, {"A", false, 0, 0}}},
    {"Mux", "017F0000", DecodeStatus::kOk, {{"A", true, 127, 127}}}, // bytes past the length: ignored
    {"Ext", "000105", DecodeStatus::kOk, {{"Sub", true, 1, 1}, {"X", true, 5, 5}, {"Y", false, 0, 0}}},
    {"Ext", "000405", DecodeStatus::kOk, {{"Sub", true, 4, 4}, {"X", false, 0, 0}, {"Y", true, 5, 5}}},
    {"Ext", "010105", DecodeStatus::kUnknownMultiplexerValue, {{"Sub", false, 0, 0}, {"X", false, 0, 0}}},
    {"Ext", "000905", DecodeStatus::kUnknownMultiplexerValue, {{"Sub", true, 9, 9}, {"Y", false, 0, 0}}},
};

std::vector<uint8_t> bytes(const char* hex)
{
    std::vector<uint8_t> out;
    for (size_t i = 0; hex[i] && hex[i + 1]; i += 2) {
        unsigned v = 0;
        std::sscanf(hex + i, "%2x", &v);
        out.push_back(uint8_t(v));
    }
    return out;
}

bool same_double(double a, double b)
{
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof a) == 0;
}

void test_dbc_decode_worked_examples(void** state)
{
    (void)state;
    const DbcDatabase db = parse_dbc(kWorked, "t.dbc");
    for (const DecodeCase& c : kDecode) {
        const DbcMessage& m = db.messages[size_t(db.message_index(c.message))];
        const std::vector<uint8_t> data = bytes(c.hex);
        std::vector<DbcValue> out(m.signals.size());
        const DecodeStatus st = decode(m, data.data(), data.size(), out.data());
        if (st != c.status) fail_msg("%s %s: status %d, want %d", c.message, c.hex, int(st), int(c.status));
        for (const Want& w : c.want) {
            if (!w.signal) break;
            const DbcSignalRef r = db.signal_ref(c.message, w.signal);
            assert_true(r.signal >= 0);
            const DbcValue& v = out[size_t(r.signal)];
            if (v.present != w.present) fail_msg("%s %s %s: present %d", c.message, c.hex, w.signal, v.present);
            if (!w.present) continue;
            if (v.raw != w.raw || !same_double(v.physical, w.physical))
                fail_msg("%s %s %s: raw %#llx physical %a, want %#llx %a", c.message, c.hex, w.signal,
                         (unsigned long long)v.raw, v.physical, (unsigned long long)w.raw, w.physical);
        }
    }
}

// What the reader keeps: ids, lengths, cycle times (a message's, the default, 0 = none),
// units in UTF-8 (0xB0 is Windows-1252's degree sign), value names, multiplexers, look-ups.
void test_dbc_read_worked_file(void** state)
{
    (void)state;
    const DbcDatabase db = parse_dbc(kWorked, "t.dbc");
    assert_int_equal(db.messages.size(), 4);
    assert_int_equal(db.nodes.size(), 2);
    const DbcMessage* fd = db.find(0x0CF004FE, true);
    assert_non_null(fd);
    assert_null(db.find(0x0CF004FE, false));
    assert_string_equal(fd->name.c_str(), "Fd");
    assert_int_equal(fd->length_bytes, 32);
    assert_int_equal(int(fd->signals[1].type), int(ValueType::kFloat32));
    assert_int_equal(int(fd->signals[2].type), int(ValueType::kFloat64));
    assert_true(*fd->cycle_time_ms == 100);
    const DbcMessage& drive = db.messages[0];
    assert_true(drive.cycle_time_ms && *drive.cycle_time_ms == 20);
    assert_false(db.messages[2].cycle_time_ms.has_value());
    assert_string_equal(drive.signals[1].unit.c_str(), "\xc2\xb0"
                                                       "C");
    assert_true(drive.signals[1].has_range && drive.signals[1].minimum == -100 && drive.signals[1].maximum == 100);
    assert_false(drive.signals[3].has_range);
    assert_int_equal(drive.signals[0].value_names.size(), 2);
    DbcValue v{255, 255, true};
    assert_string_equal(value_name(drive.signals[0], v)->c_str(), "Max");
    v.raw = 7;
    assert_null(value_name(drive.signals[0], v));
    const DbcMessage& ext = db.messages[3];
    assert_true(ext.multiplexed && ext.signals[0].is_multiplexer && ext.signals[1].is_multiplexer);
    assert_int_equal(ext.signals[1].multiplexer, 0);
    assert_int_equal(ext.signals[3].multiplexer, 1);
    assert_true(ext.signals[3].multiplexer_values.size() == 1 && ext.signals[3].multiplexer_values[0].lo == 2 &&
                ext.signals[3].multiplexer_values[0].hi == 5);
    const DbcSignalRef r = db.signal_ref("Drive", "Speed");
    assert_true(r.message == 0 && r.signal == 2);
    assert_int_equal(db.signal_ref("Drive", "Nope").signal, -1);
    assert_int_equal(db.signal_ref("Nope", "Speed").message, -1);
}

// Accepted shapes: NS_ and BS_ sections, // comments, CR LF, comments of every object,
// long names, extra senders, Vector__XXX dropped, VECTOR__INDEPENDENT_SIG_MSG dropped,
// alternatives of one multiplexer sharing bits, statements read and dropped, VAL_TABLE_.
void test_dbc_read_accepted_shapes(void** state)
{
    (void)state;
    const char text[] = "VERSION \"1.0\"\r\n"
                        "NS_ :\r\n\tNS_DESC_\r\n\tCM_\r\n\tSG_MUL_VAL_\r\n"
                        "BS_: 500 : 1,2\r\n"
                        "BU_: Ecu Gw // a comment\r\n"
                        "VAL_TABLE_ OnOff 1 \"On\" 0 \"Off\" ;\r\n"
                        "BO_ 1 M: 2 Ecu\r\n"
                        " SG_ S M : 0|4@1+ (1,0) [0|0] \"\" Vector__XXX\r\n"
                        " SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" Gw,Ecu\r\n"
                        " SG_ B m2 : 8|8@1+ (1,0) [0|0] \"\" Gw\r\n"
                        "BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\r\n"
                        " SG_ Lone : 0|8@1+ (1,0) [0|0] \"\" Vector__XXX\r\n"
                        "BO_TX_BU_ 1 : Gw,Ecu;\r\n"
                        "EV_ Env: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\r\n"
                        "CM_ \"bus\";\r\nCM_ BU_ Ecu \"node\";\r\nCM_ BO_ 1 \"two\r\nlines\";\r\n"
                        "CM_ SG_ 1 A \"say \\\"A\\\"\";\r\n"
                        "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\r\n"
                        "BA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\r\n"
                        "BA_ \"SystemSignalLongSymbol\" SG_ 1 B \"B_with_a_long_name\";\r\n"
                        "BA_ \"SystemMessageLongSymbol\" BO_ 1 \"M_long\";\r\n"
                        "SIG_GROUP_ 1 G 1 : A B;\r\n";
    const DbcDatabase db = parse_dbc(text, "t.dbc");
    assert_int_equal(db.messages.size(), 1);
    const DbcMessage& m = db.messages[0];
    assert_string_equal(m.name.c_str(), "M_long");
    assert_string_equal(m.comment.c_str(), "two\nlines");
    assert_true(m.senders == (std::vector<std::string>{"Ecu", "Gw"}));
    assert_true(m.signals[0].receivers.empty());
    assert_true(m.signals[1].receivers == (std::vector<std::string>{"Gw", "Ecu"}));
    assert_string_equal(m.signals[1].comment.c_str(), "say \"A\"");
    assert_string_equal(m.signals[2].name.c_str(), "B_with_a_long_name");
    assert_int_equal(db.signal_ref("M_long", "B_with_a_long_name").signal, 2);
    assert_int_equal(db.value_tables.at("OnOff").size(), 2);
    assert_string_equal(db.value_tables.at("OnOff")[0].name.c_str(), "Off");
}

struct ErrorCase {
    const char* name;
    const char* dbc;
    const char* message; // what() after "t.dbc:"
};

#define SG(def) " SG_ " def " [0|0] \"\" E\n"
const ErrorCase kErrors[] = {
    {"overlap", "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1,0)") SG("B : 4|8@1+ (1,0)"),
     "3: signals B and A (line 2) of message M (0x1) share bit 4"},
    {"overlap_be_le", "BO_ 1 M: 8 E\n" SG("A : 7|8@0+ (1,0)") SG("B : 0|1@1+ (1,0)"),
     "3: signals B and A (line 2) of message M (0x1) share bit 0"},
    {"past_length", "BO_ 1 M: 1 E\n" SG("A : 4|8@1+ (1,0)"),
     "2: signal A of message M (0x1): 8 bits from start bit 4 (@1) end past the message's 1 bytes"},
    {"past_length_be", "BO_ 1 M: 2 E\n" SG("A : 3|16@0+ (1,0)"),
     "2: signal A of message M (0x1): 16 bits from start bit 3 (@0) end past the message's 2 bytes"},
    {"mux_same_value", "BO_ 1 M: 2 E\n" SG("S M : 0|8@1+ (1,0)") SG("A m1 : 8|8@1+ (1,0)") SG("B m1 : 12|4@1+ (1,0)"),
     "4: signals B and A (line 3) of message M (0x1) share bit 12"},
    {"mux_child_on_mux", "BO_ 1 M: 2 E\n" SG("S M : 0|8@1+ (1,0)") SG("A m1 : 4|8@1+ (1,0)"),
     "3: signals A and S (line 2) of message M (0x1) share bit 4"},
    {"mux_child_on_plain", "BO_ 1 M: 2 E\n" SG("S M : 0|8@1+ (1,0)") SG("A m1 : 8|8@1+ (1,0)") SG("P : 15|1@1+ (1,0)"),
     "4: signals P and A (line 3) of message M (0x1) share bit 15"},
    {"ext_mux_ranges_meet",
     "BO_ 1 M: 2 E\n" SG("S M : 0|8@1+ (1,0)") SG("A m1 : 8|8@1+ (1,0)")
         SG("B m4 : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A S 1-3;\nSG_MUL_VAL_ 1 B S 3-5;\n",
     "4: signals B and A (line 3) of message M (0x1) share bit 8"},
    {"duplicate_id", "BO_ 1 M: 8 E\nBO_ 1 N: 8 E\n", "2: message N: id 1 is also message M's (line 1)"},
    {"duplicate_name", "BO_ 1 M: 8 E\nBO_ 2 M: 8 E\n", "2: message M (0x2): the name is also message 0x1's (line 1)"},
    {"duplicate_signal", "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1,0)") SG("A : 8|8@1+ (1,0)"),
     "3: signal A appears twice in message M (0x1) (line 2)"},
    {"duplicate_long_name",
     "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1,0)") SG("B : 8|8@1+ (1,0)") "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
                                                                    "BA_ \"SystemSignalLongSymbol\" SG_ 1 B \"A\";\n",
     "3: signal A appears twice in message M (0x1) (line 2)"},
    {"standard_id_too_big", "BO_ 2048 M: 8 E\n",
     "1: message M: standard frame id 0x800 is more than 11 bits (an extended id has bit 31 set: 2147485696)"},
    {"extended_id_too_big", "BO_ 4294967295 M: 8 E\n",
     "1: message M: extended frame id 0x7FFFFFFF is more than 29 bits"},
    {"id_not_integer", "BO_ 1.5 M: 8 E\n", "1: message id 1.5 is not an integer in 0..4294967295"},
    {"length_over_64", "BO_ 1 M: 65 E\n", "1: message M: length 65 is more than 64 bytes"},
    {"signal_length_0", "BO_ 1 M: 8 E\n" SG("A : 0|0@1+ (1,0)"),
     "2: signal A of message M (0x1): length 0 is not 1..64 bits"},
    {"signal_length_65", "BO_ 1 M: 16 E\n" SG("A : 0|65@1+ (1,0)"),
     "2: signal A of message M (0x1): length 65 is not 1..64 bits"},
    {"float_16_bits", "BO_ 1 M: 8 E\n" SG("A : 0|16@1+ (1,0)") "SIG_VALTYPE_ 1 A : 1;\n",
     "3: signal A: a float (SIG_VALTYPE_ 1) is 32 or 64 bits, not 16"},
    {"valtype_3", "BO_ 1 M: 8 E\n" SG("A : 0|32@1+ (1,0)") "SIG_VALTYPE_ 1 A : 3;\n",
     "3: SIG_VALTYPE_ 3 is not 0, 1 (float) or 2 (double)"},
    {"valtype_no_message", "BO_ 1 M: 8 E\n" SG("A : 0|32@1+ (1,0)") "SIG_VALTYPE_ 2 A : 1;\n",
     "3: SIG_VALTYPE_: no message has id 2"},
    {"val_no_signal", "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1,0)") "VAL_ 1 Z 0 \"zero\" ;\n",
     "3: VAL_: message M (0x1) has no signal Z"},
    {"val_not_integer", "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1,0)") "VAL_ 1 A 0.5 \"half\" ;\n",
     "3: value 0.5 is not a 64-bit integer"},
    {"attribute_undefined", "BO_ 1 M: 8 E\nBA_ \"GenMsgCycleTime\" BO_ 1 10;\n",
     "2: attribute \"GenMsgCycleTime\" has no BA_DEF_"},
    {"attribute_not_number", "BO_ 1 M: 8 E\nBA_DEF_ BO_ \"X\" INT 0 10;\nBA_ \"X\" BO_ 1 \"abc\";\n",
     "3: attribute \"X\": value \"abc\" is not a number (it is INT)"},
    {"attribute_type", "BA_DEF_ BO_ \"X\" BOOL;\n", "1: attribute type BOOL is not INT, HEX, FLOAT, STRING or ENUM"},
    {"missing_colon", "BO_ 1 M 8 E\n", "1: expected ':', found '8'"},
    {"missing_sign", "BO_ 1 M: 8 E\n SG_ A : 0|8@1 (1,0) [0|0] \"\" E\n",
     "2: expected '+' (unsigned) or '-' (signed), found '('"},
    {"byte_order_2", "BO_ 1 M: 8 E\n" SG("A : 0|8@2+ (1,0)"),
     "2: byte order 2 is neither 0 (big-endian) nor 1 (little-endian)"},
    {"factor_overflow", "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1e999,0)"), "2: factor 1e999 is not a finite number"},
    {"unterminated_string", "BO_ 1 M: 8 E\nCM_ \"abc;\n", "2: a string without its closing quote"},
    {"unexpected_character", "BO_ 1 M: 8 E\n" SG("A : 0|8@1+ (1,0)") "$\n", "3: unexpected character '$'"},
    {"byte_outside_string", "BU_: E\n\xb0\n", "2: byte 0xB0 outside a string"},
    {"not_windows_1252", "CM_ \"\x81\";\n", "1: byte 0x81 in a string is neither UTF-8 nor Windows-1252"},
    {"not_a_keyword", "VERSION \"\"\nFOO 1;\n", "2: expected a DBC keyword, found 'FOO'"},
    {"signal_outside_message", SG("A : 0|8@1+ (1,0)"), "1: SG_ outside a message: a signal follows its BO_"},
    {"skipped_without_semicolon", "BU_: E\nEV_ X: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 E\n",
     "2: a statement without its closing ';'"},
    {"end_of_file", "BO_ 1 M: 8", "1: expected the message's sender, found the end of the file"},
    {"marker", "BO_ 1 M: 8 E\n" SG("A x3 : 0|8@1+ (1,0)"), "2: signal A: multiplexer marker x3 is not M, mN or mNM"},
    {"marker_without_multiplexer", "BO_ 1 M: 8 E\n" SG("A m1 : 0|8@1+ (1,0)"),
     "2: signal A of message M (0x1) is marked m1 but the message has no multiplexer (M)"},
    {"two_multiplexers", "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)") SG("T M : 8|8@1+ (1,0)") SG("A m1 : 16|8@1+ (1,0)"),
     "4: signal A of message M (0x1) is marked m1 but the message has 2 multiplexers and no SG_MUL_VAL_ names the one "
     "that selects it"},
    {"mul_val_no_signal", "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)") "SG_MUL_VAL_ 1 Z S 1-1;\n",
     "3: SG_MUL_VAL_: message M (0x1) has no signal Z"},
    {"mul_val_no_message", "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)") "SG_MUL_VAL_ 9 Z S 1-1;\n",
     "3: SG_MUL_VAL_: no message has id 9"},
    {"mul_val_not_multiplexer",
     "BO_ 1 M: 8 E\n" SG("S : 0|8@1+ (1,0)") SG("A m1 : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A S 1-1;\n",
     "4: SG_MUL_VAL_: signal S of message M (0x1) is not a multiplexer (M or mNM)"},
    {"mul_val_unmarked", "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)") SG("A : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A S 1-1;\n",
     "4: SG_MUL_VAL_: signal A of message M (0x1) has no multiplexer marker (mN)"},
    {"mul_val_twice",
     "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)")
         SG("A m1 : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A S 1-1;\nSG_MUL_VAL_ 1 A S 2-2;\n",
     "5: SG_MUL_VAL_: a second entry for signal A (the first: line 4)"},
    {"mul_val_range", "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)") SG("A m1 : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A S 1 5;\n",
     "4: multiplexer range 1 5 is not LO-HI"},
    {"mul_val_empty", "BO_ 1 M: 8 E\n" SG("S M : 0|8@1+ (1,0)") SG("A m1 : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A S 5-3;\n",
     "4: multiplexer range 5-3 is empty"},
    {"float_multiplexer", "BO_ 1 M: 8 E\n" SG("S M : 0|32@1+ (1,0)") "SIG_VALTYPE_ 1 S : 1;\n",
     "2: signal S of message M (0x1): a multiplexer is an integer signal, not a float"},
    {"multiplexer_cycle",
     "BO_ 1 M: 8 E\n" SG("A m0M : 0|8@1+ (1,0)")
         SG("B m0M : 8|8@1+ (1,0)") "SG_MUL_VAL_ 1 A B 0-0;\nSG_MUL_VAL_ 1 B A 0-0;\n",
     "2: signal A of message M (0x1): its multiplexers select each other in a cycle"},
};
#undef SG

void test_dbc_errors(void** state)
{
    (void)state;
    for (const ErrorCase& c : kErrors) {
        const std::string want = std::string("t.dbc:") + c.message;
        try {
            parse_dbc(c.dbc, "t.dbc");
            fail_msg("%s: accepted, want \"%s\"", c.name, want.c_str());
        } catch (const dexmon::ConfigError& e) {
            if (want != e.what()) fail_msg("%s:\n  got  \"%s\"\n  want \"%s\"", c.name, e.what(), want.c_str());
        }
    }
}

// The file itself: through util/file_read.hpp's bounded read, errors naming it.
void test_dbc_read_file_errors(void** state)
{
    (void)state;
    const struct {
        const char* path;
        const char* message;
    } cases[] = {
        {"/nonexistent/x.dbc", "/nonexistent/x.dbc: cannot open the file: No such file or directory"},
        {"/tmp", "/tmp: is a directory, not a regular file (a DBC file must be a file)"},
        {"/dev/zero", "/dev/zero: is a character device, not a regular file (a DBC file must be a file)"},
    };
    for (const auto& c : cases) {
        try {
            read_dbc(c.path);
            fail_msg("%s: accepted", c.path);
        } catch (const dexmon::ConfigError& e) {
            assert_string_equal(e.what(), c.message);
        }
    }
    char path[] = "/tmp/test_dbc_XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    const std::string text = "BO_ 1 M: 8 E\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" E\n SG_ B : 7|1@1+ (1,0) [0|0] \"\" E\n";
    assert_int_equal(write(fd, text.data(), text.size()), ssize_t(text.size()));
    close(fd);
    try {
        read_dbc(path);
        fail_msg("overlap accepted");
    } catch (const dexmon::ConfigError& e) {
        assert_string_equal(
            e.what(), (std::string(path) + ":3: signals B and A (line 2) of message M (0x1) share bit 7").c_str());
    }
    unlink(path);
}

void test_dbc_decode_allocates_nothing(void** state)
{
    (void)state;
    const DbcDatabase db = parse_dbc(kWorked, "t.dbc");
    std::vector<DbcValue> out(8);
    uint8_t data[kMaxFrameBytes];
    for (size_t i = 0; i < sizeof data; ++i) data[i] = uint8_t(i * 37 + 11);
    g_allocs = 0;
    g_counting = true;
    for (int k = 0; k < 1000; ++k)
        for (const DbcMessage& m : db.messages) {
            data[0] = uint8_t(k);
            decode(m, data, sizeof data, out.data());
            (void)value_name(m.signals[0], out[0]);
            (void)db.find(m.id, m.extended);
        }
    g_counting = false;
    assert_int_equal(g_allocs, 0);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dbc_decode_worked_examples), cmocka_unit_test(test_dbc_read_worked_file),
        cmocka_unit_test(test_dbc_read_accepted_shapes),   cmocka_unit_test(test_dbc_errors),
        cmocka_unit_test(test_dbc_read_file_errors),       cmocka_unit_test(test_dbc_decode_allocates_nothing),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
