// The replay's reader: a candump log read, split into lines and parsed on a thread of its own,
// ahead of the consumer, and handed over in batches of frames through a ring.
//
// A fast replay parses on one core while the daemon evaluates on the other. The thread
// allocates nothing after the start; malformed lines, timestamp faults and clock steps are
// counted in each batch and said on stderr (rate-limited), a read error once with its place.
//
// Input: the file's bytes as they come (poll, then read what is there: a pipe's frames are
// handed over as they arrive, not when a block is full), gzip inflated by zlib (concatenated
// members too; bytes after the last one are ignored, as gzip does), anything else taken as
// text. Every wait for input also waits for the reader's end, so destroying it is prompt with
// stdin idle.
// Not a candump log: when kProbeLines lines, or the lines of the first kProbeBytes of text,
// fail before one frame parses (or the log ends with lines but no frame), the reader says so
// once, "this is not a candump log (N lines, none parsed; looks like ...)" with
// log_guess.hpp's guess and advice, counts it as a read error (the log could not be read) and
// ends there. Malformed lines before the first frame are said for the first kProbeSaid only.
// An empty (or blank) log is a log without frames, not an error.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "dexmon/can/frame_source.hpp"

namespace dexmon::can {

class LogReader {
public:
    static constexpr int64_t kProbeLines = 100;
    static constexpr uint64_t kProbeBytes = 65536;
    static constexpr int64_t kProbeSaid = 3;

    struct Batch {
        int64_t malformed_lines;  // so far (cumulative), count
        int64_t timestamp_faults; // so far, count (ClockGuard)
        int64_t clock_steps;      // so far, count (ClockGuard)
        int64_t read_errors;      // 1 once the file could not be read to its end (or is not a log)
        uint32_t n;               // frames that follow
        uint32_t end;             // 1: the log ended after these frames
        uint32_t drained;         // 1: the input had nothing more when this batch was handed over
        Frame f[kReplayBatch];
    };

    // FILE (a regular file, util/file_read.hpp) or "-" for stdin; throws std::runtime_error
    // naming the file when it cannot be opened. The thread starts at once.
    explicit LogReader(const std::string& path);
    ~LogReader();
    // The oldest batch, waiting for the reader until until_mono_us (util::mono_us()) if none is
    // ready; nullptr if none came by then. Valid until the next call.
    const Batch* next(int64_t until_mono_us);

private:
    class Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace dexmon::can
