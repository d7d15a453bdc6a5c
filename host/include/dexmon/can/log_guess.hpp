// What a replay log that is not a candump log looks like, from its first bytes, and what to do
// with it: the replay's "this is not a candump log" summary (log_reader.hpp). Pure.
#pragma once
#include <string_view>

namespace dexmon::can {

// `what` names the content ("xz-compressed data"); the advice is todo, then the file's path
// when with_path, then todo_tail (e.g. "convert it: python -m can.logconvert " FILE " OUT.log").
struct LogGuess {
    const char* what;
    const char* todo;
    bool with_path;
    const char* todo_tail;
};

// head: the log's first bytes (after gzip's inflation when it is a gzip); any length, the
// first kGuessBytes are looked at. Known: xz, bzip2, zstd, lz4, zip and 7z data, Vector BLF,
// LCM event logs, pcap and pcapng captures, SQLite databases, ELF executables (by their
// magic); Vector ASC (`date ` or `base hex` in its first lines), PEAK TRC (`;$FILEVERSION`
// or a `;###` header), python-can CSV, candump's screen output (`  can0  123   [2]  11 22`),
// comma- or tab-separated text, other text; else binary data.
constexpr size_t kGuessBytes = 512;
LogGuess guess_log_format(std::string_view head) noexcept;

} // namespace dexmon::can
