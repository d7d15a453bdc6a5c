// DBC files (the CAN database format of Vector's CANdb++) read into messages and signals, and
// CAN / CAN FD payloads decoded against them signal by signal, as cantools decodes them.
//
// Read: BO_ messages (bit 31 of the id: extended), SG_ signals (@0 big-endian Motorola in
// cantools' bit numbering, @1 little-endian; + unsigned, - two's complement), simple (M, mN)
// and extended multiplexing (mNM, SG_MUL_VAL_), SIG_VALTYPE_ floats, VAL_ / VAL_TABLE_ value
// names, BO_TX_BU_ senders, CM_ comments, BA_DEF_ / BA_DEF_DEF_ / BA_ attributes for
// GenMsgCycleTime and the System*LongSymbol names. Statements nothing here uses (EV_,
// SIG_GROUP_, BA_REL_, ...) are read to their ';' and dropped. Every error is a ConfigError
// "FILE:LINE: what is wrong", e.g.
//   "arm.dbc:14: signal Speed of message Drive (0x181): bits 48..71 end past the message's 8 bytes"
//   "arm.dbc:15: signals Torque and Speed (line 14) of message Drive (0x181) share bit 50"
// Strings (units, comments, value names) are UTF-8: a file that is not valid UTF-8 is read
// as Windows-1252, the encoding CANdb++ writes and cantools assumes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dexmon/config/config.hpp"
#include "dexmon/util/file_read.hpp"

namespace dexmon::adapter {

// A DBC is text; the largest public ones are ~1 MB.
inline constexpr util::FileKind kDbcFile{"DBC file", uint64_t(16) << 20}; // 16 MiB
constexpr size_t kMaxFrameBytes = 64;                                     // CAN FD
constexpr unsigned kMaxSignalBits = 64;

enum class ByteOrder : uint8_t { kBigEndian, kLittleEndian };              // @0, @1
enum class ValueType : uint8_t { kUnsigned, kSigned, kFloat32, kFloat64 }; // +, -, SIG_VALTYPE_ 1, 2

struct DbcValueName {
    int64_t value;
    std::string name;
};
using DbcValueNames = std::vector<DbcValueName>; // sorted by value, values distinct

// An inclusive range of multiplexer values (mN: {N, N}; SG_MUL_VAL_ "3-7": {3, 7}).
struct DbcMuxRange {
    int64_t lo, hi;
};

// How a raw value becomes the physical one, chosen at load to give cantools' result to the
// last bit: Python computes raw * factor + offset exactly in integers when both are whole
// numbers, and raw * factor exactly when the factor is written as an integer.
enum class Scaling : uint8_t {
    kIdentity,     // factor 1, offset 0: the raw value
    kExactInt,     // whole factor and offset: (raw * f + o) in 128-bit integers, rounded once
    kExactProduct, // integer-written factor, fractional offset: double(raw * f) + o
    kDouble,       // double(raw) * f + o
};

// What decode() needs of a signal, precomputed by the reader.
struct DbcSignalPlan {
    uint8_t first_byte = 0; // the lowest payload byte holding one of its bits
    uint8_t bytes = 1;      // how many bytes from there (1..9)
    uint8_t shift = 0;      // right shift of those bytes' concatenation (in the signal's byte order)
    uint64_t mask = 0;      // length_bits ones
    Scaling scaling = Scaling::kIdentity;
    int64_t factor_int = 0, offset_int = 0; // kExactInt, kExactProduct
};

struct DbcSignal {
    std::string name;         // SystemSignalLongSymbol where given, else the SG_ name
    int line = 0;             // of its SG_
    uint16_t start_bit = 0;   // as written: the LSB (@1) or the MSB (@0, cantools' numbering)
    uint16_t length_bits = 0; // 1..64 (floats: 32 or 64)
    ByteOrder byte_order = ByteOrder::kLittleEndian;
    ValueType type = ValueType::kUnsigned;
    double factor = 1, offset = 0;
    bool has_range = false; // false when written [0|0], as cantools reads it
    double minimum = 0, maximum = 0;
    std::string unit;
    std::vector<std::string> receivers; // without Vector__XXX
    std::string comment;                // CM_ SG_
    DbcValueNames value_names;          // VAL_
    bool is_multiplexer = false;        // M or mNM
    // The raw value of `multiplexer` selects (cantools takes int() of its physical value: the
    // same for the unscaled multiplexers of every file of its test suite).
    int multiplexer = -1;                        // index of the signal whose value selects this one; -1: always there
    std::vector<DbcMuxRange> multiplexer_values; // the values of `multiplexer` that select it
    std::vector<DbcMuxRange> known_values;       // a multiplexer's values that select a signal or have a name
    DbcSignalPlan plan;
};

struct DbcMessage {
    uint32_t id = 0; // 11 or 29 bits
    bool extended = false;
    std::string name; // SystemMessageLongSymbol where given, else the BO_ name
    int line = 0;
    uint8_t length_bytes = 0;         // the DLC field: 0..64
    std::vector<std::string> senders; // BO_ sender then BO_TX_BU_, without Vector__XXX
    std::string comment;
    std::optional<double> cycle_time_ms; // GenMsgCycleTime (or its BA_DEF_DEF_), when not 0
    std::vector<DbcSignal> signals;      // in file order
    std::vector<uint16_t> decode_order;  // every multiplexer before the signals it selects
    bool multiplexed = false;
};

// Where a signal is: message index into DbcDatabase::messages, signal index into its signals.
struct DbcSignalRef {
    int message = -1, signal = -1;
};

struct DbcDatabase {
    std::string path;
    std::vector<DbcMessage> messages;                  // in file order (VECTOR__INDEPENDENT_SIG_MSG dropped)
    std::vector<std::string> nodes;                    // BU_
    std::map<std::string, DbcValueNames> value_tables; // VAL_TABLE_

    // The message of a frame, or nullptr: no allocation (a sorted index built at load).
    const DbcMessage* find(uint32_t id, bool extended) const noexcept;
    int message_index(std::string_view name) const noexcept; // -1 if none
    // "MESSAGE" and "SIGNAL" (as the signal map names them), or {-1, -1}.
    DbcSignalRef signal_ref(std::string_view message, std::string_view signal) const noexcept;

    std::vector<std::pair<uint32_t, int>> by_key; // find()'s index: (id | extended << 31, message), sorted
};

// Reads PATH (a regular file of at most kDbcFile.max_bytes) or throws ConfigError.
DbcDatabase read_dbc(const std::string& path);
// The same on TEXT, errors naming NAME as the file.
DbcDatabase parse_dbc(std::string_view text, const std::string& name);

struct DbcValue {
    uint64_t raw = 0;     // the field's bits: sign-extended when signed (int64_t(raw)), IEEE bits when float
    double physical = 0;  // raw * factor + offset (Scaling says how it is rounded)
    bool present = false; // false: its multiplexer is absent or has another value
};

enum class DecodeStatus : uint8_t {
    kOk,
    kShortFrame,              // fewer bytes than the message's length: nothing decoded
    kUnknownMultiplexerValue, // a multiplexer's value selects no signal and has no name (cantools
                              // refuses such a frame); the other signals are decoded
};

// Decodes DATA (LEN bytes; bytes past the message's length are ignored, as cantools does) into
// OUT[i] for every signal i of MSG. Allocates nothing.
DecodeStatus decode(const DbcMessage& msg, const uint8_t* data, size_t len, DbcValue* out) noexcept;

// The raw value as a number: int64_t for signed, uint64_t for unsigned (as __int128); a float's bits.
inline __int128 raw_integer(const DbcSignal& s, const DbcValue& v) noexcept
{
    return s.type == ValueType::kSigned ? __int128(int64_t(v.raw)) : __int128(v.raw);
}
// The VAL_ name of a value, or nullptr (floats have none).
const std::string* value_name(const DbcSignal& s, const DbcValue& v) noexcept;

} // namespace dexmon::adapter
