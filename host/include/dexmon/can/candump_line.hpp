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
//   FRAME := ID '#' BODY | XLID '#' XLHDR '#' DATA{0..2048}
//   ID    := 3 hex digits <= 7FF: 11-bit
//          | 4..8 hex digits < 20000000: 29-bit (is_extended; python-can writes an id it does
//            not know as extended with %03X, so 4..7 digits)
//          | 8 hex digits 2xxxxxxx: an error frame (is_error, id = its class bits)
//   BODY  := DATA{0..8} ['_' RAW]                 classic data frame (dlc = the byte count)
//          | ('R' | 'r') [LEN ['_' RAW]]         remote frame: dlc = LEN (0..8, default 0),
//                                                 no data; RAW only after LEN 8
//          | '#' FLAGS DATA{0..64}               CAN FD (FLAGS one hex digit: BRS, ESI)
//   DATA{a..b}: a..b bytes, two hex digits each (either case); RAW := one hex digit 9..F, a
//   classic frame's raw DLC beyond 8, only after 8 data bytes (not kept)
//   XLID  := 5 hex digits: VCID (2) and priority (3, <= 7FF); XLHDR := FLAGS ':' SDT ':' AF,
//   2, 2 and 8 hex digits: CAN XL (id = the priority; VCID, SDT, AF not kept)
// `DROPCOUNT: ...` (candump's note of frames the socket dropped) and blank lines are IGNORED.
//
// Frame::format tells the kinds apart. A remote, FD or XL frame is a frame like any other for
// the counts (frames read, unknown ids): no input adapter maps one. An FD or XL frame carries
// its first min(length, 8) bytes in data, dlc = that number; the rest of its payload and its
// length beyond 8 are dropped here (every consumer of a Frame reads at most 8 bytes).
// Examples (the table of tests/unit/test_candump_log.cpp):
//   `(1702460000.123456) can0 181#A0B1C2D3E4F5A607`  -> id 0x181, dlc 8, rx_us 1702460000123456
//   `(1702460000.123456) can0 080#01`                -> SYNC, dlc 1
//   `(1702460000.123456) can0 20000040#0000000000000000` -> error frame, class CAN_ERR_BUSOFF
//   `(1.5) vcan0 7FF#`                                -> id 0x7FF, dlc 0, rx_us 1500000
//   `(2459565876.494607) can4368 4444444#5566778899AABBCC R` -> 29-bit 0x4444444, dlc 8
//   `(2.510001) can1 100#R T`                         -> remote, id 0x100, dlc 0
//   `(30.005021) can0 300##111C2030405060708 R`       -> FD, id 0x300, dlc 8 (of 9 bytes)
// Rejected (MALFORMED): a missing or bad stamp, no interface, a 1-, 2- or 9-digit id, a 3-digit
// id > 7FF, an 8-digit one with bit 30 or 31 set, bad or odd hex, more data bytes than the
// kind allows, anything else after the data, lines longer than kMaxLineChars.
enum class LineKind { FRAME, IGNORED, MALFORMED };
constexpr size_t kMaxIfaceChars = 64;
// The longest CAN XL line (2048 data bytes, the longest interface name) with room for blanks.
constexpr size_t kMaxLineChars = 4352;

LineKind parse_candump_line(std::string_view line, Frame& out) noexcept;
// The same without its fast path for the common shape (what tests compare that path with).
LineKind parse_candump_line_general(std::string_view line, Frame& out) noexcept;

} // namespace dexmon::can
