// The candump -l line grammar: one log line -> a Frame, pure (what the replay, its tests and
// its fuzz target share). The replay of a whole log is candump_log.hpp's.
#pragma once
#include <cstddef>
#include <string_view>

#include "dexmon/can/frame_source.hpp"

namespace dexmon::can {

// Accepted line: `(SEC.FRAC) IFACE ID#HEX` with optional trailing blanks / CR.
//   SEC: 1..12 digits; FRAC: 1..9 digits (candump writes 6), scaled to microseconds.
//   IFACE: 1..15 chars without blanks. ID: 3 hex digits (11-bit, <= 0x7FF) or 8 hex digits
//   (29-bit; with bit 0x20000000 set it is an error frame, as candump logs them).
//   HEX: 0..16 hex digits, an even number -> DLC = digits/2.
// Examples (the table of tests/unit/test_candump_log.cpp):
//   `(1702460000.123456) can0 181#A0B1C2D3E4F5A607` -> id 0x181, dlc 8, rx_us 1702460000123456
//   `(1702460000.123456) can0 080#01`               -> SYNC, dlc 1
//   `(1702460000.123456) can0 20000040#0000000000000000` -> error frame, class CAN_ERR_BUSOFF
//   `(1.5) vcan0 7FF#`                               -> id 0x7FF, dlc 0, rx_us 1500000
// Rejected (MALFORMED): missing or bad timestamp, no interface, id not 3 or 8 hex digits or
// > 0x7FF, bad or odd hex, more than 8 data bytes, CAN FD (`##`), remote frames (`#R`),
// a `_` raw-DLC suffix, anything after the data, lines longer than kMaxLineChars.
// Blank (whitespace-only) lines are IGNORED, not counted.
enum class LineKind { FRAME, IGNORED, MALFORMED };
constexpr size_t kMaxLineChars = 160;

LineKind parse_candump_line(std::string_view line, Frame& out) noexcept;
// The same without its fast path for the common shape (what tests compare that path with).
LineKind parse_candump_line_general(std::string_view line, Frame& out) noexcept;

} // namespace dexmon::can
