// DBC tokens -> the file's statements as written (Source), by the grammar cantools reads:
// statements in any order, each SG_ belonging to the BO_ before it.
#include <charconv>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "dbc_source.hpp"

namespace dexmon::adapter::detail {

namespace {

const std::set<std::string, std::less<>> kKeywords = {"BA_",          "BA_DEF_",
                                                      "BA_DEF_DEF_",  "BA_DEF_DEF_REL_",
                                                      "BA_DEF_REL_",  "BA_DEF_SGTYPE_",
                                                      "BA_REL_",      "BA_SGTYPE_",
                                                      "BO_",          "BO_TX_BU_",
                                                      "BS_",          "BU_",
                                                      "BU_BO_REL_",   "BU_EV_REL_",
                                                      "BU_SG_REL_",   "CAT_",
                                                      "CAT_DEF_",     "CM_",
                                                      "ENVVAR_DATA_", "EV_",
                                                      "EV_DATA_",     "FILTER",
                                                      "NS_",          "NS_DESC_",
                                                      "SG_",          "SG_MUL_VAL_",
                                                      "SGTYPE_",      "SGTYPE_VAL_",
                                                      "SIG_GROUP_",   "SIG_TYPE_REF_",
                                                      "SIG_VALTYPE_", "SIGTYPE_VALTYPE_",
                                                      "VAL_",         "VAL_TABLE_",
                                                      "VERSION"};

// Statements read to their ';' and dropped: nothing here uses them.
const std::set<std::string, std::less<>> kSkipped = {
    "EV_",         "ENVVAR_DATA_",  "SIG_GROUP_",     "BA_DEF_REL_", "BA_DEF_DEF_REL_",
    "BA_REL_",     "CAT_DEF_",      "CAT_",           "FILTER",      "SGTYPE_",
    "SGTYPE_VAL_", "SIG_TYPE_REF_", "BA_DEF_SGTYPE_", "BA_SGTYPE_",  "SIGTYPE_VALTYPE_",
    "EV_DATA_",    "BU_EV_REL_",    "BU_SG_REL_",     "BU_BO_REL_"};

class Parser {
public:
    Parser(const std::vector<Token>& t, const std::string& file) : t_(t), file_(file) { src_.file = file; }

    Source run()
    {
        while (i_ < t_.size()) statement();
        return std::move(src_);
    }

private:
    // --- tokens
    const Token& peek(size_t ahead = 0) const
    {
        static const Token kEnd{TokenKind::kPunct, "", 0};
        return i_ + ahead < t_.size() ? t_[i_ + ahead] : kEnd;
    }
    int line() const { return i_ < t_.size() ? t_[i_].line : (t_.empty() ? 1 : t_.back().line); }
    bool at_punct(char c) const
    {
        return peek().kind == TokenKind::kPunct && peek().text.size() == 1 && peek().text[0] == c;
    }
    bool at_keyword(std::string_view k) const { return peek().kind == TokenKind::kWord && peek().text == k; }
    bool at_name() const { return peek().kind == TokenKind::kWord && !kKeywords.count(peek().text); }
    [[noreturn]] void expected(const std::string& what) const
    {
        const Token& t = peek();
        fail(file_, line(),
             "expected " + what + ", found " +
                 (i_ >= t_.size()                ? std::string("the end of the file")
                  : t.kind == TokenKind::kString ? "a string"
                                                 : "'" + t.text + "'"));
    }
    void punct(char c)
    {
        if (!at_punct(c)) expected(std::string("'") + c + "'");
        ++i_;
    }
    const Token& take(TokenKind k, const char* what)
    {
        if (peek().kind != k) expected(what);
        return t_[i_++];
    }
    std::string name(const char* what = "a name")
    {
        if (!at_name()) expected(what);
        return t_[i_++].text;
    }
    std::string string() { return take(TokenKind::kString, "a string").text; }
    const Token& number() { return take(TokenKind::kNumber, "a number"); }
    uint64_t unsigned_number(const char* what, uint64_t max)
    {
        const Token& t = number();
        uint64_t v = 0;
        const char* b = t.text.data() + (t.text[0] == '+');
        const auto r = std::from_chars(b, t.text.data() + t.text.size(), v);
        if (!is_integer_text(t.text) || t.text[0] == '-' || r.ec != std::errc() || v > max)
            fail(file_, t.line, what + std::string(" ") + t.text + " is not an integer in 0.." + std::to_string(max));
        return v;
    }
    int64_t signed_number(const Token& t, const char* what) const
    {
        int64_t v = 0;
        const char* b = t.text.data() + (t.text[0] == '+');
        const auto r = std::from_chars(b, t.text.data() + t.text.size(), v);
        if (!is_integer_text(t.text) || r.ec != std::errc())
            fail(file_, t.line, what + std::string(" ") + t.text + " is not a 64-bit integer");
        return v;
    }
    double real(const Token& t, const char* what) const
    {
        double v = 0;
        const char* b = t.text.data() + (t.text[0] == '+');
        const auto r = std::from_chars(b, t.text.data() + t.text.size(), v);
        if (r.ec != std::errc() || !std::isfinite(v))
            fail(file_, t.line, what + std::string(" ") + t.text + " is not a finite number");
        return v;
    }
    uint64_t message_id() { return unsigned_number("message id", 0xFFFFFFFFu); }

    // --- statements
    void statement();
    void message();
    void signal(SourceMessage& m);
    void comment();
    void attribute_definition();
    void attribute_default();
    void attribute();
    void value_names();
    void value_table();
    void value_type();
    void mux_values();
    void tx_senders();
    void skip_to_semicolon();
    DbcValueNames pairs(const char* what);

    const std::vector<Token>& t_;
    const std::string& file_;
    size_t i_ = 0;
    Source src_;
};

void Parser::statement()
{
    if (peek().kind != TokenKind::kWord || !kKeywords.count(peek().text)) expected("a DBC keyword");
    const std::string k = t_[i_++].text;
    if (k == "VERSION") {
        string();
    } else if (k == "NS_") { // the new-symbols list: up to the next "KEYWORD :"
        punct(':');
        while (i_ < t_.size() && !(peek(1).kind == TokenKind::kPunct && peek(1).text == ":")) ++i_;
    } else if (k == "BS_") { // bit timing: "BS_:" with an optional "BAUD : BTR1 , BTR2"
        punct(':');
        if (peek().kind == TokenKind::kNumber) {
            number();
            punct(':');
            number();
            punct(',');
            number();
        }
    } else if (k == "BU_") {
        punct(':');
        while (at_name()) src_.nodes.push_back(t_[i_++].text);
    } else if (k == "BO_") {
        message();
    } else if (k == "SG_") {
        --i_;
        fail(file_, line(), "SG_ outside a message: a signal follows its BO_");
    } else if (k == "CM_") {
        comment();
    } else if (k == "BA_DEF_") {
        attribute_definition();
    } else if (k == "BA_DEF_DEF_") {
        attribute_default();
    } else if (k == "BA_") {
        attribute();
    } else if (k == "VAL_") {
        value_names();
    } else if (k == "VAL_TABLE_") {
        value_table();
    } else if (k == "SIG_VALTYPE_") {
        value_type();
    } else if (k == "SG_MUL_VAL_") {
        mux_values();
    } else if (k == "BO_TX_BU_") {
        tx_senders();
    } else if (kSkipped.count(k)) {
        skip_to_semicolon();
    } else {
        --i_;
        expected("a DBC statement");
    }
}

void Parser::skip_to_semicolon()
{
    const int start = line();
    while (i_ < t_.size() && !at_punct(';')) ++i_;
    if (i_ >= t_.size()) fail(file_, start, "a statement without its closing ';'");
    ++i_;
}

void Parser::message()
{
    SourceMessage m;
    m.line = t_[i_ - 1].line;
    m.dbc_id = message_id();
    m.name = name("a message name");
    punct(':');
    m.length_bytes = unsigned_number("message length", 0xFFFFFFFFu);
    m.sender = name("the message's sender");
    while (at_keyword("SG_")) {
        ++i_;
        signal(m);
    }
    src_.messages.push_back(std::move(m));
}

// SG_ NAME [MARKER] : START|LENGTH@ORDER SIGN (FACTOR,OFFSET) [MIN|MAX] "UNIT" RECEIVER,...
void Parser::signal(SourceMessage& m)
{
    SourceSignal s;
    DbcSignal& g = s.signal;
    g.line = t_[i_ - 1].line;
    g.name = name("a signal name");
    if (at_name()) s.marker = t_[i_++].text;
    punct(':');
    g.start_bit = uint16_t(unsigned_number("start bit", 65535));
    punct('|');
    g.length_bits = uint16_t(unsigned_number("signal length", 65535));
    punct('@');
    const Token& order = number();
    if (order.text != "0" && order.text != "1")
        fail(file_, order.line, "byte order " + order.text + " is neither 0 (big-endian) nor 1 (little-endian)");
    g.byte_order = order.text == "0" ? ByteOrder::kBigEndian : ByteOrder::kLittleEndian;
    if (!at_punct('+') && !at_punct('-')) expected("'+' (unsigned) or '-' (signed)");
    g.type = t_[i_++].text == "-" ? ValueType::kSigned : ValueType::kUnsigned;
    punct('(');
    const Token& factor = number();
    punct(',');
    const Token& offset = number();
    punct(')');
    g.factor = real(factor, "factor");
    g.offset = real(offset, "offset");
    s.factor_text = factor.text;
    s.offset_text = offset.text;
    punct('[');
    const Token& lo = number();
    punct('|');
    const Token& hi = number();
    punct(']');
    g.has_range = !(lo.text == "0" && hi.text == "0");
    g.minimum = real(lo, "minimum");
    g.maximum = real(hi, "maximum");
    g.unit = string();
    if (at_name()) {
        g.receivers.push_back(t_[i_++].text);
        while (at_punct(',') && (++i_, true)) g.receivers.push_back(name("a receiver"));
    }
    m.signals.push_back(std::move(s));
}

// CM_ [SG_ ID NAME | BO_ ID | BU_ NAME | EV_ NAME] "TEXT" ;
void Parser::comment()
{
    Comment c;
    if (at_keyword("SG_")) {
        ++i_;
        c.object = Object::kSignal;
        c.dbc_id = message_id();
        c.signal = name("a signal name");
    } else if (at_keyword("BO_")) {
        ++i_;
        c.object = Object::kMessage;
        c.dbc_id = message_id();
    } else if (at_keyword("BU_") || at_keyword("EV_")) {
        c.object = peek().text == "BU_" ? Object::kNode : Object::kEnvVar;
        ++i_;
        c.signal = name();
    }
    c.text = string();
    punct(';');
    src_.comments.push_back(std::move(c));
}

// BA_DEF_ [SG_|BO_|BU_|EV_] "NAME" TYPE [VALUES] ;
void Parser::attribute_definition()
{
    if (at_keyword("SG_") || at_keyword("BO_") || at_keyword("BU_") || at_keyword("EV_")) ++i_;
    AttrDef d;
    d.line = line();
    const std::string n = string();
    d.type = name("an attribute type");
    if (d.type != "INT" && d.type != "HEX" && d.type != "FLOAT" && d.type != "STRING" && d.type != "ENUM")
        fail(file_, d.line, "attribute type " + d.type + " is not INT, HEX, FLOAT, STRING or ENUM");
    while (!at_punct(';')) {
        if (peek().kind == TokenKind::kString)
            d.enum_values.push_back(string());
        else if (peek().kind == TokenKind::kNumber)
            number();
        else if (at_punct(','))
            ++i_;
        else
            expected("the attribute's values or ';'");
    }
    ++i_;
    src_.attr_defs[n] = std::move(d);
}

void Parser::attribute_default()
{
    const std::string n = string();
    if (peek().kind != TokenKind::kNumber && peek().kind != TokenKind::kString) expected("a value");
    src_.attr_defaults.emplace_back(n, t_[i_++]);
    punct(';');
}

// BA_ "NAME" [BO_ ID | SG_ ID SIGNAL | BU_ NODE | EV_ VAR] VALUE ;
void Parser::attribute()
{
    AttrSet a;
    a.line = line();
    a.name = string();
    if (at_keyword("BO_")) {
        ++i_;
        a.object = Object::kMessage;
        a.dbc_id = message_id();
    } else if (at_keyword("SG_")) {
        ++i_;
        a.object = Object::kSignal;
        a.dbc_id = message_id();
        a.object_name = name("a signal name");
    } else if (at_keyword("BU_") || at_keyword("EV_")) {
        a.object = peek().text == "BU_" ? Object::kNode : Object::kEnvVar;
        ++i_;
        a.object_name = name();
    }
    if (peek().kind != TokenKind::kNumber && peek().kind != TokenKind::kString) expected("an attribute value");
    a.value = t_[i_++];
    punct(';');
    src_.attrs.push_back(std::move(a));
}

DbcValueNames Parser::pairs(const char* what)
{
    DbcValueNames out;
    while (peek().kind == TokenKind::kNumber) {
        const Token& v = number();
        const int64_t value = signed_number(v, what);
        std::string text = string();
        out.push_back(DbcValueName{value, std::move(text)});
    }
    punct(';');
    return out;
}

// VAL_ [ID] SIGNAL (VALUE "NAME")* ;   (without an id: an environment variable's, dropped)
void Parser::value_names()
{
    SignalNames v;
    v.line = line();
    const bool has_id = peek().kind == TokenKind::kNumber;
    if (has_id) v.dbc_id = message_id();
    v.signal = name("a signal name");
    v.names = pairs("value");
    if (has_id && !v.names.empty()) src_.value_names.push_back(std::move(v));
}

void Parser::value_table()
{
    const std::string n = name("a value table name");
    src_.value_tables[n] = pairs("value");
}

// SIG_VALTYPE_ ID SIGNAL : TYPE ;
void Parser::value_type()
{
    SignalType v;
    v.line = line();
    v.dbc_id = message_id();
    v.signal = name("a signal name");
    punct(':');
    v.type = unsigned_number("SIG_VALTYPE_ type", 0xFFFFFFFFu);
    punct(';');
    src_.value_types.push_back(std::move(v));
}

// SG_MUL_VAL_ ID SIGNAL MULTIPLEXER LO-HI, ... ;   ("3-7" is the numbers 3 and -7 to a tokenizer)
void Parser::mux_values()
{
    MuxValues v;
    v.line = line();
    v.dbc_id = message_id();
    v.signal = name("a signal name");
    v.multiplexer = name("a multiplexer signal name");
    for (;;) {
        const Token& lo = number();
        const Token& hi = number();
        const std::string text = lo.text + (hi.text[0] == '-' ? "" : " ") + hi.text;
        if (hi.text[0] != '-' || !is_integer_text(lo.text) || lo.text[0] == '-')
            fail(file_, lo.line, "multiplexer range " + text + " is not LO-HI");
        const int64_t l = signed_number(lo, "multiplexer value"), h = -signed_number(hi, "multiplexer value");
        if (h < l) fail(file_, lo.line, "multiplexer range " + text + " is empty");
        v.ranges.push_back(DbcMuxRange{l, h});
        if (!at_punct(',')) break;
        ++i_;
    }
    punct(';');
    src_.mux_values.push_back(std::move(v));
}

// BO_TX_BU_ ID : NODE, ... ;
void Parser::tx_senders()
{
    TxSenders t;
    t.dbc_id = message_id();
    punct(':');
    t.nodes.push_back(name("a node name"));
    while (at_punct(',') && (++i_, true)) t.nodes.push_back(name("a node name"));
    punct(';');
    src_.tx_senders.push_back(std::move(t));
}

} // namespace

bool is_integer_text(const std::string& t)
{
    size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
    if (i == t.size()) return false;
    for (; i < t.size(); ++i)
        if (t[i] < '0' || t[i] > '9') return false;
    return true;
}

Source parse_statements(const std::vector<Token>& tokens, const std::string& file)
{
    return Parser(tokens, file).run();
}

} // namespace dexmon::adapter::detail
