// Listen-only SocketCAN raw-socket FrameSource: kernel id filters, error frames, kernel rx
// timestamps, SO_RXQ_OVFL drops, recvmmsg batches; reopens with backoff when the link drops.
#pragma once
#include <memory>
#include <string>

#include "dexmon/can/frame_source.hpp"

namespace dexmon::can {

// Socket setup (the order socketcan_source.cpp applies it):
//   socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW)
//   CAN_RAW_FILTER       one exact filter per protocol id (dxm_frames.h dxm_protocol_ids),
//                        mask CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG: no RTR, no 29-bit
//   CAN_RAW_ERR_FILTER   CAN_ERR_BUSOFF | CAN_ERR_CRTL (error-warning/passive, controller
//                        overflow) | CAN_ERR_RESTARTED
//   CAN_RAW_RECV_OWN_MSGS 0, CAN_RAW_LOOPBACK 0 (it never sends; nothing of ours to see)
//   SO_RCVBUFFORCE rcvbuf_mb (needs CAP_NET_ADMIN), else SO_RCVBUF rcvbuf_mb (capped by
//                        net.core.rmem_max; a smaller buffer than asked: one stderr line)
//   SO_TIMESTAMPNS 1     kernel rx time (CLOCK_REALTIME, ns) in each message's cmsg
//   SO_RXQ_OVFL 1        the socket's cumulative drop counter in each message's cmsg
//   bind to the interface; the interface must be IFF_UP.
// It never calls write/send: the monitor is listen-only (doc/PROTOCOL.md).
// Link trouble: ENETDOWN / ENODEV / ENXIO from recvmmsg, POLLERR/POLLHUP, or the interface
// found not IFF_UP (checked each second while idle) -> close, stats().interface_up = false,
// one stderr line; reopen attempts after 100 ms, doubling to 1 s; on success
// stats().reopens += 1 and one stderr line. kernel_drops adds up over reopened sockets.
// Time: the kernel's rx stamps and the wall clock are CLOCK_REALTIME less the steps of that
// clock seen against CLOCK_MONOTONIC (can/clock_guard.hpp RealtimeSteps: a set clock is
// bridged at once, with one stderr line, counted in stats().clock_steps); the stamps then go
// through a ClockGuard without step bridging (a lone stamp far off is a timestamp fault;
// frames the kernel queued late stay late frames).
// now_us() never runs ahead of a frame still queued in the socket: after a full batch it is
// the newest rx time read; otherwise the wall time the socket was last seen empty (a poll
// timeout or a short batch), minus 1 ms for the kernel's stamp-to-queue gap. With the link
// down it is the wall clock minus 1 ms, so inputs go stale.
std::unique_ptr<FrameSource> open_socketcan(const std::string& iface, double rcvbuf_mb = 8);

} // namespace dexmon::can
