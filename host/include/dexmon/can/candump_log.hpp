// A FrameSource replaying a candump -l log (plain or .gz via zlib) in real time, scaled time
// (--speed X) or as fast as possible; its lines are candump_line.hpp's grammar.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "dexmon/can/candump_line.hpp"
#include "dexmon/can/frame_source.hpp"

namespace dexmon::can {

struct ReplayOptions {
    double speed = 1.0; // log seconds per wall second; ignored when fast
    bool fast = false;  // as fast as possible (time = frame timestamps)
};

// Opens FILE, a regular file (util/file_read.hpp: a device, FIFO or directory is refused at
// once), or "-" for stdin; zlib reads plain and gzip alike. Throws std::runtime_error naming
// the file when it cannot be opened. Malformed lines are counted in stats().malformed_lines,
// logged to stderr (at most 20 a second of log time) and dropped. The stamps go through a
// ClockGuard (clock_guard.hpp) on the reader thread: its faults and steps are counted in
// stats() and logged with their line. A file that cannot be read to its end (a gzip cut short
// or corrupt) is reported once with the line and byte where it stopped; the source then ends
// there with stats().read_errors = 1.
std::unique_ptr<FrameSource> open_candump_log(const std::string& path, const ReplayOptions& opt);

} // namespace dexmon::can
