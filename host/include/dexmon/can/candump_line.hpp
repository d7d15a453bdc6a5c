// The candump -l line grammar: one log line -> a Frame, pure (what the replay, its tests and
// its fuzz target share). The replay of a whole log is candump_log.hpp's.
#pragma once
#include <cstddef>
#include <string_view>

#include "dexmon/can/frame_source.hpp"

namespace dexmon::can {

// The lines can-utils (candump -l / -L, asc2log) and python-can (can.CanutilsLogWriter,
// `python -m can.logconvert X.blf X.log`) write:
//
//   LINE  := '(' SEC '.' FRAC ')' WS IFACE WS FRAME [WS DIR]      (blanks around it allowed)
//   SEC   := 1..12 digits; FRAC := 1..9 digits (6 written; more are truncated to microseconds)
//   WS    := 1 or more spaces or tabs (candump pads IFACE on the left when names differ)
//   IFACE := 1..kMaxIfaceChars characters, no blank (python-can writes its channel's name)
//   DIR   := R | T (received, transmitted; either case): candump -x, python-can
//   FRAME := ID '#' DATA{0..8} ['_' RAW]
//   ID    := 3 hex digits <= 7FF: 11-bit
//          | 4..8 hex digits < 20000000: 29-bit (is_extended; python-can writes an id it does
//            not know as extended with %03X, so 4..7 digits)
//          | 8 hex digits 2xxxxxxx: an error frame (is_error, id = its class bits)
//   DATA{a..b}: a..b bytes, two hex digits each (either case), dlc = their number; RAW := one
//   hex digit 9..F, a classic frame's raw DLC beyond 8, only after 8 data bytes (not kept)
// `DROPCOUNT: ...` (candump's note of frames the socket dropped) and blank lines are IGNORED.
//
// Examples (the table of tests/unit/test_candump_log.cpp):
//   `(1702460000.123456) can0 181#A0B1C2D3E4F5A607`  -> id 0x181, dlc 8, rx_us 1702460000123456
//   `(1702460000.123456) can0 080#01`                -> SYNC, dlc 1
//   `(1702460000.123456) can0 20000040#0000000000000000` -> error frame, class CAN_ERR_BUSOFF
//   `(1.5) vcan0 7FF#`                                -> id 0x7FF, dlc 0, rx_us 1500000
//   `(2459565876.494607) can4368 4444444#5566778899AABBCC R` -> 29-bit 0x4444444, dlc 8
// Rejected (MALFORMED): a missing or bad stamp, no interface, a 1-, 2- or 9-digit id, a 3-digit
// id > 7FF, an 8-digit one with bit 30 or 31 set, bad or odd hex, more than 8 data bytes, CAN
// FD (`##`), remote frames (`#R`), anything else after the data, lines longer than
// kMaxLineChars.
enum class LineKind { FRAME, IGNORED, MALFORMED };
constexpr size_t kMaxIfaceChars = 64;
constexpr size_t kMaxLineChars = 160;

LineKind parse_candump_line(std::string_view line, Frame& out) noexcept;
// The same without its fast path for the common shape (what tests compare that path with).
LineKind parse_candump_line_general(std::string_view line, Frame& out) noexcept;

} // namespace dexmon::can
