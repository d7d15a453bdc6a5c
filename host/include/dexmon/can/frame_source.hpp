// One received CAN frame with its receive time, and the interface every CAN input
// (SocketCAN socket, candump log) implements: "the next batch of frames".
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace dexmon::can {

// What kind of frame: a classic data frame, or one no input adapter maps (counted as unknown).
enum class FrameFormat : uint8_t {
    CLASSIC, // CAN 2.0 data frame, 0..8 bytes
    REMOTE,  // remote transmission request: dlc = the length asked for, no data
    FD,      // CAN FD: its first min(length, 8) bytes, dlc = that number
    XL,      // CAN XL: id = its priority, its first min(length, 8) bytes, dlc = that number
};

// Error frames keep SocketCAN's encoding: `is_error` set, `id` = error class bits
// (CAN_ERR_BUSOFF, CAN_ERR_CRTL, ...), data[1] = controller status (CAN_ERR_CRTL_*).
// Example: candump line `(1702460000.000100) can0 181#0000000000000000`
//   -> id 0x181, dlc 8, data all 0, rx_us 1702460000000100, is_error false.
struct Frame {
    uint32_t id = 0;                           // 11- or 29-bit identifier (error class bits when is_error)
    uint8_t dlc = 0;                           // 0..8
    uint8_t data[8] = {};                      // bytes beyond dlc are 0
    bool is_error = false;                     // a SocketCAN error frame (CAN_ERR_FLAG)
    bool is_extended = false;                  // 29-bit identifier (not part of the protocol: counted as unknown)
    FrameFormat format = FrameFormat::CLASSIC; // anything but CLASSIC: counted as unknown
    int64_t rx_us = 0;                         // receive time, us since Unix epoch (kernel timestamp or log time)
};
// The replay's ring and batches move frames by the million: the format fits the padding.
static_assert(sizeof(Frame) == 24, "Frame stays 24 bytes");

// Cumulative counters and state of a source; read by the daemon once per status.
struct SourceStats {
    int64_t frames_read = 0;          // frames delivered, count
    int64_t malformed_lines = 0;      // log lines that did not parse (dropped), count
    int64_t kernel_drops = 0;         // SO_RXQ_OVFL drop counter (cumulative over reopens), count
    int64_t reopens = 0;              // successful reopens after the interface went down, count
    bool interface_up = true;         // false while the interface is down or gone
    int64_t interface_changed_us = 0; // when interface_up last changed (now_us() time base)
    bool at_end = false;              // a replay reached its end
    int64_t read_errors = 0;          // a replay stopped before the end of its file (0 or 1), count
    int64_t timestamp_faults = 0;     // frames re-stamped by the clock guard (clock_guard.hpp), count
    int64_t clock_steps = 0;          // clock steps the clock guard bridged, count
    // How far the reader is behind: at the last read that left frames queued (a full batch),
    // the wall clock then less the newest rx stamp read; 0 once the queue is seen empty, and
    // always 0 for a replay (its time is the log's). us.
    int64_t lag_us = 0;
};

// Batch sizes: a live socket reads up to kLiveBatch frames a call (recvmmsg), a replay hands
// over up to kReplayBatch; a caller's buffer of kMaxBatch frames takes either.
constexpr size_t kLiveBatch = 64;
constexpr size_t kReplayBatch = 256;
constexpr size_t kMaxBatch = kReplayBatch;

class FrameSource {
public:
    virtual ~FrameSource() = default;
    // Wait at most timeout_ms for frames, then return up to max of them in `out`
    // (0 on timeout, interface down or end of log). Never throws after construction;
    // trouble is reported in stats() and on stderr.
    virtual size_t next_batch(Frame* out, size_t max, int timeout_ms) = 0;
    // The source's notion of "now", us since Unix epoch: the wall clock for a live bus,
    // the log time for a replay (never ahead of the next undelivered frame).
    virtual int64_t now_us() const = 0;
    virtual const SourceStats& stats() const = 0;
    // "socketcan:vcan0" or "replay:FILE".
    virtual const std::string& name() const = 0;
};

} // namespace dexmon::can
