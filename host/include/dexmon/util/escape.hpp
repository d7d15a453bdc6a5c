// Untrusted text made safe to print or log: every byte outside printable ASCII, and the
// backslash, written as \xNN (\\ for a backslash), so no name or comment from the bus or a journal
// can forge a log line ("\ndexmond: ...") or drive the operator's terminal (ESC[2J).
//
// Example: escape("bob\n\x1b[2J", buf, sizeof buf) -> "bob\x0a\x1b[2J" (the text, not the bytes).
#pragma once
#include <cstddef>
#include <string>

namespace dexmon::util {

// Into dst (cap > 0: always NUL-terminated, cut at a whole escape); no heap.
inline void escape(const char* src, char* dst, size_t cap) noexcept
{
    static const char* hex = "0123456789abcdef";
    size_t at = 0;
    for (const unsigned char* p = reinterpret_cast<const unsigned char*>(src ? src : ""); *p; ++p) {
        const bool plain = *p >= 0x20 && *p < 0x7f && *p != '\\';
        const size_t need = plain ? 1 : (*p == '\\' ? 2 : 4);
        if (at + need >= cap) break;
        if (plain) {
            dst[at++] = char(*p);
        } else if (*p == '\\') {
            dst[at++] = '\\';
            dst[at++] = '\\';
        } else {
            dst[at++] = '\\';
            dst[at++] = 'x';
            dst[at++] = hex[*p >> 4];
            dst[at++] = hex[*p & 15];
        }
    }
    if (cap) dst[at] = 0;
}

inline std::string escaped(const std::string& s)
{
    std::string out(4 * s.size() + 1, '\0');
    escape(s.c_str(), &out[0], out.size());
    out.resize(std::char_traits<char>::length(out.c_str()));
    return out;
}

} // namespace dexmon::util
