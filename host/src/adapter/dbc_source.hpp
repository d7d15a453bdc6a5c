// The DBC reader's inside: a file's statements as written (dbc_read.cpp) before the checks
// and the resolution of names, multiplexers and attributes that make a DbcDatabase (dbc.cpp).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "dexmon/adapter/dbc.hpp"

namespace dexmon::adapter::detail {

enum class TokenKind : uint8_t { kNumber, kWord, kString, kPunct };

struct Token {
    TokenKind kind = TokenKind::kPunct;
    std::string text; // a string's content (escapes undone, UTF-8), else as written
    int line = 0;
};

struct SourceSignal {
    DbcSignal signal; // name, line, bits, order, sign, range, unit, receivers filled
    std::string marker;
    std::string factor_text, offset_text;
};

struct SourceMessage {
    uint64_t dbc_id = 0; // as written: bit 31 = extended
    std::string name, sender;
    int line = 0;
    uint64_t length_bytes = 0;
    std::vector<SourceSignal> signals;
};

// BA_DEF_ (with its BA_DEF_DEF_ default) and BA_.
struct AttrDef {
    std::string type; // INT, HEX, FLOAT, STRING, ENUM
    std::vector<std::string> enum_values;
    int line = 0;
    bool has_default = false;
    Token default_value;
};
enum class Object : uint8_t { kDatabase, kMessage, kSignal, kNode, kEnvVar };
struct AttrSet {
    std::string name;
    Object object = Object::kDatabase;
    uint64_t dbc_id = 0;
    std::string object_name; // the signal, node or variable
    Token value;
    int line = 0;
};

// VAL_, SIG_VALTYPE_, SG_MUL_VAL_, CM_, BO_TX_BU_: each refers to a message by its DBC id.
struct SignalNames {
    uint64_t dbc_id = 0;
    std::string signal;
    DbcValueNames names;
    int line = 0;
};
struct SignalType {
    uint64_t dbc_id = 0;
    std::string signal;
    uint64_t type = 0;
    int line = 0;
};
struct MuxValues {
    uint64_t dbc_id = 0;
    std::string signal, multiplexer;
    std::vector<DbcMuxRange> ranges;
    int line = 0;
};
struct Comment {
    Object object = Object::kDatabase;
    uint64_t dbc_id = 0;
    std::string signal, text;
};
struct TxSenders {
    uint64_t dbc_id = 0;
    std::vector<std::string> nodes;
};

struct Source {
    std::string file;
    std::vector<SourceMessage> messages;
    std::vector<std::string> nodes;
    std::map<std::string, DbcValueNames> value_tables;
    std::map<std::string, AttrDef> attr_defs;
    std::vector<std::pair<std::string, Token>> attr_defaults;
    std::vector<AttrSet> attrs;
    std::vector<SignalNames> value_names;
    std::vector<SignalType> value_types;
    std::vector<MuxValues> mux_values;
    std::vector<Comment> comments;
    std::vector<TxSenders> tx_senders;
};

[[noreturn]] void fail(const std::string& file, int line, const std::string& why);
// "message NAME (0x123)", "message NAME (extended 0x18FEF100)"
std::string describe(const DbcMessage& m);
// [-+]?[0-9]+: a number Python's int() reads.
bool is_integer_text(const std::string& t);
// The tokens of TEXT (cantools' token rules), or ConfigError naming FILE:LINE.
std::vector<Token> tokenize(std::string_view text, const std::string& file);
// The statements of TOKENS, or ConfigError.
Source parse_statements(const std::vector<Token>& tokens, const std::string& file);
// Checks and resolves SOURCE into the database (dbc.cpp).
DbcDatabase build_database(Source&& source);
// Each signal's multiplexer and the values that select it (dbc_mux.cpp), from the markers
// (M, mN, mNM) of SOURCE and its SG_MUL_VAL_ entries, as cantools resolves them.
void resolve_multiplexers(const std::string& file, DbcMessage& m, const SourceMessage& source,
                          const std::map<std::string, int>& by_short_name, const std::vector<const MuxValues*>& values);
// How the signal's physical value is computed (FACTOR_TEXT: as written), and the message's
// signal plans, decode order and multiplexers' known values (dbc_plan.cpp).
void choose_scaling(DbcSignal& s, const std::string& factor_text);
void plan_message(DbcMessage& m);

} // namespace dexmon::adapter::detail
