// DBC text -> tokens, by cantools' token rules: NUMBER [-+]?\d+\.?\d*([eE][+-]?\d+)?, WORD
// [A-Za-z0-9_]+, "STRING" (\" inside is a quote), the punctuation ( ) [ ] , | @ ; : and a sign
// + or -; blanks and // comments between them. Line ends inside strings become LF, as
// Python's text mode (cantools') reads them.
#include <string>
#include <string_view>
#include <vector>

#include "dbc_source.hpp"
#include "dexmon/util/utf8.hpp"

namespace dexmon::adapter::detail {

void fail(const std::string& file, int line, const std::string& why)
{
    throw ConfigError(file + ":" + std::to_string(line) + ": " + why);
}

namespace {

// Windows-1252's 0x80..0x9F (0: undefined there, as in Python's codec); the rest is Latin-1.
constexpr uint16_t kCp1252High[32] = {0x20AC, 0,      0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021,
                                      0x02C6, 0x2030, 0x0160, 0x2039, 0x0152, 0,      0x017D, 0,
                                      0,      0x2018, 0x2019, 0x201C, 0x201D, 0x2022, 0x2013, 0x2014,
                                      0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, 0,      0x017E, 0x0178};

void append_utf8(std::string& out, unsigned cp)
{
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

class Lexer {
public:
    Lexer(std::string_view text, const std::string& file)
        : s_(text), file_(file), cp1252_(util::utf8_invalid_at(text) != std::string_view::npos)
    {
    }

    std::vector<Token> run()
    {
        while (skip_blanks(), i_ < s_.size()) {
            const char c = s_[i_];
            const bool sign = (c == '-' || c == '+') && digit(i_ + 1);
            if (digit(i_) || sign)
                number();
            else if (word_char(c))
                word();
            else if (c == '"')
                string();
            else if (std::string_view("()[],|@;:+-").find(c) != std::string_view::npos)
                push(TokenKind::kPunct, std::string(1, c), line_), ++i_;
            else
                fail(file_, line_, unexpected(c));
        }
        return std::move(out_);
    }

private:
    static bool word_char(char c)
    {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    }
    bool digit(size_t i) const { return i < s_.size() && s_[i] >= '0' && s_[i] <= '9'; }
    static std::string hex_byte(unsigned u)
    {
        static const char* hex = "0123456789ABCDEF";
        return std::string("byte 0x") + hex[(u >> 4) & 15] + hex[u & 15];
    }
    static std::string unexpected(char c)
    {
        const unsigned u = (unsigned char)c;
        if (u < 0x20 || u >= 0x7F) return hex_byte(u) + " outside a string";
        return std::string("unexpected character '") + c + "'";
    }

    void push(TokenKind k, std::string text, int line) { out_.push_back(Token{k, std::move(text), line}); }

    // LF, CR LF and a lone CR each end a line.
    bool newline(size_t i) const
    {
        return s_[i] == '\n' || (s_[i] == '\r' && (i + 1 == s_.size() || s_[i + 1] != '\n'));
    }

    void skip_blanks()
    {
        while (i_ < s_.size()) {
            const char c = s_[i_];
            if (newline(i_)) ++line_;
            if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
                ++i_;
            } else if (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '/') {
                while (i_ < s_.size() && !newline(i_)) ++i_;
            } else {
                return;
            }
        }
    }

    void number()
    {
        const size_t b = i_;
        if (s_[i_] == '-' || s_[i_] == '+') ++i_;
        while (digit(i_)) ++i_;
        if (i_ < s_.size() && s_[i_] == '.') ++i_;
        while (digit(i_)) ++i_;
        if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
            size_t j = i_ + 1;
            if (j < s_.size() && (s_[j] == '-' || s_[j] == '+')) ++j;
            if (digit(j)) {
                i_ = j;
                while (digit(i_)) ++i_;
            }
        }
        push(TokenKind::kNumber, std::string(s_.substr(b, i_ - b)), line_);
    }

    void word()
    {
        const size_t b = i_;
        while (i_ < s_.size() && word_char(s_[i_])) ++i_;
        push(TokenKind::kWord, std::string(s_.substr(b, i_ - b)), line_);
    }

    // Up to the next quote not preceded by a backslash; without one, as cantools' regular
    // expression backtracks, up to the last \" (its backslash then kept).
    void string()
    {
        const int line = line_;
        size_t j = i_ + 1, last_escape = std::string_view::npos;
        while (j < s_.size() && s_[j] != '"') {
            if (s_[j] == '\\' && j + 1 < s_.size() && s_[j + 1] == '"') last_escape = ++j;
            ++j;
        }
        if (j >= s_.size()) {
            if (last_escape == std::string_view::npos) fail(file_, line, "a string without its closing quote");
            j = last_escape;
        }
        std::string raw;
        for (size_t k = i_ + 1; k < j; ++k) {
            if (s_[k] == '\\' && k + 1 < j && s_[k + 1] == '"') continue;
            if (s_[k] == '\r' && k + 1 < j && s_[k + 1] == '\n') continue; // CR LF: LF, as Python reads text
            if (newline(k)) ++line_;
            raw += s_[k] == '\r' ? '\n' : s_[k];
        }
        i_ = j + 1;
        push(TokenKind::kString, cp1252_ ? from_cp1252(raw, line) : raw, line);
    }

    std::string from_cp1252(const std::string& raw, int line) const
    {
        std::string out;
        for (char c : raw) {
            const unsigned u = (unsigned char)c;
            const unsigned cp = (u >= 0x80 && u < 0xA0) ? kCp1252High[u - 0x80] : u;
            if (cp == 0 && u != 0) fail(file_, line, hex_byte(u) + " in a string is neither UTF-8 nor Windows-1252");
            if (u == 0) fail(file_, line, "a NUL byte in a string");
            append_utf8(out, cp);
        }
        return out;
    }

    std::string_view s_;
    const std::string& file_;
    bool cp1252_;
    size_t i_ = 0;
    int line_ = 1;
    std::vector<Token> out_;
};

} // namespace

std::vector<Token> tokenize(std::string_view text, const std::string& file) { return Lexer(text, file).run(); }

} // namespace dexmon::adapter::detail
