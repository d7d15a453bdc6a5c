// What a log that is not a candump log looks like (log_guess.hpp): magic numbers first, then
// the shape of its first text lines.
#include "dexmon/can/log_guess.hpp"

#include <cstddef>

namespace dexmon::can {
namespace {

constexpr const char* kConvert = "convert it with python-can: python -m can.logconvert ";
constexpr const char* kConvertTail = " OUT.log, then replay OUT.log";

struct Magic {
    std::string_view bytes;
    LogGuess guess;
};
// (string_view literals: some magic numbers hold a NUL)
using namespace std::string_view_literals;
const Magic kMagic[] = {
    {"\xFD"
     "7zXZ\0"sv,
     {"xz-compressed data", "decompress it first: xz -dc ", true, " | dexmond --replay -"}},
    {"BZh"sv, {"bzip2-compressed data", "decompress it first: bzip2 -dc ", true, " | dexmond --replay -"}},
    {"\x28\xB5\x2F\xFD"sv, {"zstd-compressed data", "decompress it first: zstd -dc ", true, " | dexmond --replay -"}},
    {"\x04\x22\x4D\x18"sv, {"lz4-compressed data", "decompress it first: lz4 -dc ", true, " | dexmond --replay -"}},
    {"PK\x03\x04"sv, {"a zip archive", "extract the log from it first", false, ""}},
    {"7z\xBC\xAF\x27\x1C"sv, {"a 7z archive", "extract the log from it first", false, ""}},
    {"LOGG"sv, {"a Vector BLF log", kConvert, true, kConvertTail}},
    {"MDF     "sv, {"an ASAM MDF (MF4) file", kConvert, true, kConvertTail}},
    {"SQLite format 3\0"sv, {"an SQLite database (python-can's .db logs are)", kConvert, true, kConvertTail}},
    {"\xED\xA1\xDA\x01"sv, {"an LCM event log", "play it with lcm-logplayer; dexmond replays CAN logs", false, ""}},
    {"\xD4\xC3\xB2\xA1"sv, {"a pcap capture", "record the bus with candump -l", false, ""}},
    {"\xA1\xB2\xC3\xD4"sv, {"a pcap capture", "record the bus with candump -l", false, ""}},
    {"\x0A\x0D\x0D\x0A"sv, {"a pcapng capture", "record the bus with candump -l", false, ""}},
    {"\x7F"
     "ELF"sv,
     {"an executable (ELF)", "give the log, not a program", false, ""}},
};

constexpr LogGuess kAsc{"a Vector ASC log", kConvert, true, kConvertTail};
constexpr LogGuess kTrc{"a PEAK TRC log", kConvert, true, kConvertTail};
constexpr LogGuess kCsv{"a python-can CSV log", kConvert, true, kConvertTail};
constexpr LogGuess kScreen{"candump's screen output", "record with candump -l (a log file) or candump -L", false, ""};
constexpr const char* kCandumpShape = "dexmond reads candump -l logs, lines like `(1765000000.000100) can0 181#0011`";
constexpr LogGuess kCommas{"comma-separated text", kCandumpShape, false, ""};
constexpr LogGuess kTabs{"tab-separated text", kCandumpShape, false, ""};
constexpr LogGuess kText{"text of another format", kCandumpShape, false, ""};
constexpr LogGuess kBinary{"binary data", kCandumpShape, false, ""};

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

// Mostly printable ASCII or UTF-8, no NUL: text.
bool is_text(std::string_view s) noexcept
{
    size_t odd = 0;
    for (char ch : s) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (c == 0) return false;
        if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') ++odd;
    }
    return odd * 20 <= s.size(); // at most 5 % control characters
}

// `  can0  123   [2]  11 22` (candump without -l): an interface, a hex id, `[` after blanks.
bool screen_line(std::string_view l) noexcept
{
    size_t i = l.find_first_not_of(" \t");
    if (i != std::string_view::npos && l[i] == '(') i = l.find_first_of(')', i); // candump -t a: a stamp first
    if (i == std::string_view::npos) return false;
    i = l.find_first_not_of(" \t", i + (l[i] == ')'));
    const size_t iface_end = l.find_first_of(" \t", i);
    if (i == std::string_view::npos || iface_end == std::string_view::npos) return false;
    i = l.find_first_not_of(" \t", iface_end);
    if (i == std::string_view::npos) return false;
    const size_t id_from = i;
    while (i < l.size() && std::string_view("0123456789ABCDEFabcdef").find(l[i]) != std::string_view::npos) ++i;
    if (i - id_from < 3) return false;
    i = l.find_first_not_of(" \t", i);
    return i != std::string_view::npos && i > id_from && l[i] == '[';
}

LogGuess guess_text(std::string_view s) noexcept
{
    if (starts_with(s, "date ") || s.find("\nbase hex") != std::string_view::npos ||
        s.find("\nbase dec") != std::string_view::npos)
        return kAsc;
    if (starts_with(s, ";$FILEVERSION") || starts_with(s, ";###")) return kTrc;
    if (starts_with(s, "timestamp,arbitration_id")) return kCsv;
    const size_t nl = s.find('\n');
    const std::string_view first = s.substr(0, nl);
    if (screen_line(first)) return kScreen;
    if (first.find('\t') != std::string_view::npos) return kTabs;
    if (first.find(',') != std::string_view::npos) return kCommas;
    return kText;
}

} // namespace

LogGuess guess_log_format(std::string_view head) noexcept
{
    head = head.substr(0, kGuessBytes);
    for (const Magic& m : kMagic)
        if (starts_with(head, m.bytes)) return m.guess;
    return is_text(head) ? guess_text(head) : kBinary;
}

} // namespace dexmon::can
