// SocketCAN raw-socket FrameSource (listen-only); see socketcan_source.hpp.
#include "dexmon/can/socketcan_source.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "dexmon/can/clock_guard.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/log_throttle.hpp"

#include "dxm_frames.h"

namespace dexmon::can {
namespace {

using util::mono_us;
using util::realtime_us;

// CLOCK_REALTIME and CLOCK_MONOTONIC read as one pair: between realtime readings less than
// 1 ms apart (the thread preempted in between would look like a step of the clock), the best
// of 4 tries.
void read_clocks(int64_t& rt, int64_t& mono)
{
    int64_t best = INT64_MAX;
    for (int i = 0; i < 4 && best > 1000; ++i) {
        const int64_t a = realtime_us(), m = mono_us(), b = realtime_us();
        if (b - a < best) {
            best = b - a;
            rt = a + (b - a) / 2;
            mono = m;
        }
    }
}

constexpr unsigned kBatch = kLiveBatch;
constexpr int64_t kBackoffMinUs = 100000, kBackoffMaxUs = 1000000, kGuardUs = 1000;

class SocketCanSource final : public FrameSource {
public:
    SocketCanSource(const std::string& iface, int rcvbuf_bytes)
        : iface_(iface), name_("socketcan:" + iface), rcvbuf_(rcvbuf_bytes)
    {
        for (unsigned i = 0; i < kBatch; ++i) {
            iov_[i].iov_base = &frames_[i];
            iov_[i].iov_len = sizeof(can_frame);
            msgs_[i].msg_hdr.msg_iov = &iov_[i];
            msgs_[i].msg_hdr.msg_iovlen = 1;
        }
        stats_.interface_up = false;
        if (!try_open(true)) schedule_retry();
    }
    ~SocketCanSource() override { close_fd(); }

    size_t next_batch(Frame* out, size_t max, int timeout_ms) override
    {
        clock_check();
        size_t k = deliver(out, max); // frames the clock guard released earlier come first
        if (k == 0) k = read_batch(out, max, timeout_ms);
        guard_.observe(now_us()); // every frame stamped before now has been pushed
        return k;
    }

    int64_t now_us() const override
    {
        int64_t t;
        if (fd_ < 0) {
            t = wall_us() - kGuardUs; // link down: time runs on, inputs go stale
        } else if (backlog_) {
            t = last_rx_us_;
        } else {
            // every frame timestamped before the socket was last seen empty has been read; the
            // guard covers the kernel's stamp-to-queue gap
            const int64_t w = wall_us();
            t = (w < drained_us_ ? w : drained_us_) - kGuardUs;
        }
        // frames the clock guard holds or has not handed over yet are not behind us
        if ((guard_.holding() || guard_.ready()) && t > last_rx_us_) t = last_rx_us_;
        return t;
    }
    const SourceStats& stats() const override { return stats_; }
    const std::string& name() const override { return name_; }

private:
    // The system clock corrected by the steps bridged (clock_guard.hpp RealtimeSteps): the
    // source's time base, and the kernel stamps'.
    int64_t wall_us() const
    {
        int64_t rt, mono;
        read_clocks(rt, mono);
        return steps_.correct(rt, mono);
    }

    void clock_check()
    {
        int64_t rt, mono;
        read_clocks(rt, mono);
        if (!steps_.update(rt, mono)) return;
        stats_.clock_steps = steps_.steps() + guard_.steps();
        std::fprintf(stderr,
                     "dexmond: %s: the system clock stepped by %+.6f s; bridged, dexmond's time runs on without it "
                     "(%lld steps so far)\n",
                     iface_.c_str(), double(steps_.last_step_us()) * 1e-6, (long long)stats_.clock_steps);
    }

    // Up to max frames the clock guard has decided, into out; its events on stderr.
    size_t deliver(Frame* out, size_t max)
    {
        size_t k = 0;
        while (k < max && guard_.pop(out[k])) {
            if (out[k].rx_us > last_rx_us_) last_rx_us_ = out[k].rx_us;
            ++k;
        }
        stats_.frames_read += int64_t(k);
        ClockGuard::Event e;
        while (guard_.pop_event(e)) {
            if (e.kind == ClockGuard::Kind::FAULT && !fault_log_.admit(last_rx_us_)) continue;
            std::fprintf(stderr, "dexmond: %s: frame %lld: %s %+.6f s%s (%lld so far)\n", iface_.c_str(),
                         (long long)e.where,
                         e.kind == ClockGuard::Kind::FAULT ? "timestamp fault: its kernel stamp is"
                                                           : "the kernel stamps from here on are",
                         double(e.jump_us) * 1e-6,
                         e.kind == ClockGuard::Kind::FAULT ? " off, taken at the time before"
                                                           : " off the time before, taken as they are",
                         (long long)(e.kind == ClockGuard::Kind::FAULT ? guard_.faults() : guard_.steps()));
        }
        stats_.timestamp_faults = guard_.faults();
        stats_.clock_steps = steps_.steps() + guard_.steps();
        return k;
    }

    size_t read_batch(Frame* out, size_t max, int timeout_ms)
    {
        if (fd_ < 0 && !reopen(timeout_ms)) return 0;
        if (!readable(timeout_ms)) return 0;
        if (max > kBatch) max = kBatch;
        const int64_t asked_us = wall_us();
        const int n = receive(unsigned(max), asked_us);
        if (n <= 0) return 0;
        for (int i = 0; i < n; ++i) {
            Frame f;
            if (frame_of(i, f)) guard_.push(f, ++pushed_);
        }
        // A full batch may leave frames queued: until a batch comes back short, "now" is the
        // newest frame read, so no deadline overtakes a frame still in the socket.
        backlog_ = unsigned(n) == unsigned(max);
        if (!backlog_) drained_us_ = asked_us;
        last_rx_mono_us_ = mono_us();
        const size_t k = deliver(out, max);
        stats_.lag_us = backlog_ && asked_us > last_rx_us_ ? asked_us - last_rx_us_ : 0;
        return k;
    }

    // The link is down: try to reopen it when its retry is due, else wait (at most the
    // caller's timeout) for that time. True once the socket is open again.
    bool reopen(int timeout_ms)
    {
        if (mono_us() >= retry_at_us_) {
            if (try_open(false)) {
                ++stats_.reopens;
                std::fprintf(stderr, "dexmond: %s: interface up, socket reopened (%lld reopens)\n", iface_.c_str(),
                             (long long)stats_.reopens);
                return true;
            }
            schedule_retry();
        }
        int64_t wait = retry_at_us_ - mono_us();
        const int64_t cap = int64_t(timeout_ms) * 1000;
        if (wait > cap) wait = cap;
        if (wait > 0) util::sleep_us(wait);
        return false;
    }

    // Waits for frames (not while a backlog is being read); false when none came, after the
    // idle checks and a link loss the drained queue was waiting for.
    bool readable(int timeout_ms)
    {
        pollfd p{fd_, POLLIN, 0};
        const int pr = poll(&p, 1, backlog_ ? 0 : timeout_ms);
        if (pr > 0) return true;
        if (pr == 0) {
            backlog_ = false;
            stats_.lag_us = 0;
            drained_us_ = wall_us(); // nothing queued at the end of the wait
            if (lost_why_) {
                link_lost(lost_why_);
                return false;
            }
            idle_check();
        }
        return false;
    }

    // recvmmsg of up to max frames; the count, or 0 after handling what the socket said.
    int receive(unsigned max, int64_t asked_us)
    {
        for (unsigned i = 0; i < max; ++i) {
            msgs_[i].msg_hdr.msg_control = ctrl_[i];
            msgs_[i].msg_hdr.msg_controllen = sizeof ctrl_[i];
            msgs_[i].msg_hdr.msg_flags = 0;
        }
        const int n = recvmmsg(fd_, msgs_, max, MSG_DONTWAIT, nullptr);
        if (n >= 0) return n;
        const int e = errno;
        backlog_ = false;
        stats_.lag_us = 0;
        drained_us_ = asked_us;
        if (e == EINTR) return 0;
        if (e == EAGAIN || e == EWOULDBLOCK) {
            if (lost_why_) link_lost(lost_why_); // the queue is drained
            return 0;
        }
        if ((e == ENETDOWN || e == ENODEV || e == ENXIO) && !lost_why_) {
            // The kernel reports the down once and keeps the frames received before it: they
            // are read first, then the socket is closed (nothing the bus carried to this host
            // is lost to the reopen).
            lost_why_ = e == ENETDOWN ? "interface down (ENETDOWN)" : "interface gone (ENODEV)";
            backlog_ = true;
        } else if (e == ENETDOWN || e == ENODEV || e == ENXIO) {
            link_lost(lost_why_);
        } else {
            std::fprintf(stderr, "dexmond: %s: recvmmsg: %s\n", iface_.c_str(), std::strerror(e));
            link_lost("socket error");
        }
        return 0;
    }

    // Received frame i as a Frame stamped by the kernel (the kernel's drop counter taken
    // along); false for what the monitor does not read (CAN FD, remote frames).
    bool frame_of(int i, Frame& f)
    {
        if (msgs_[i].msg_len != sizeof(can_frame)) return false; // not classic CAN
        const can_frame& cf = frames_[i];
        if (cf.can_id & CAN_RTR_FLAG) return false;
        f.is_error = cf.can_id & CAN_ERR_FLAG;
        f.is_extended = !f.is_error && (cf.can_id & CAN_EFF_FLAG);
        f.id = f.is_error      ? (cf.can_id & CAN_ERR_MASK)
               : f.is_extended ? (cf.can_id & CAN_EFF_MASK)
                               : (cf.can_id & CAN_SFF_MASK);
        f.dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
        std::memcpy(f.data, cf.data, f.dlc);
        f.rx_us = 0;
        for (cmsghdr* c = CMSG_FIRSTHDR(&msgs_[i].msg_hdr); c; c = CMSG_NXTHDR(&msgs_[i].msg_hdr, c)) {
            if (c->cmsg_level != SOL_SOCKET) continue;
            if (c->cmsg_type == SCM_TIMESTAMPNS) {
                timespec ts;
                std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
                f.rx_us = int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
            } else if (c->cmsg_type == SO_RXQ_OVFL) {
                uint32_t d;
                std::memcpy(&d, CMSG_DATA(c), sizeof d);
                stats_.kernel_drops = drops_base_ + int64_t(d);
            }
        }
        f.rx_us = f.rx_us == 0 ? wall_us() : f.rx_us - steps_.bridged_us();
        return true;
    }

    bool setopt(int level, int opt, const void* v, socklen_t len, const char* what, bool quiet = false)
    {
        if (setsockopt(fd_, level, opt, v, len) == 0) return true;
        if (!quiet)
            std::fprintf(stderr, "dexmond: %s: setsockopt %s: %s\n", iface_.c_str(), what, std::strerror(errno));
        return false;
    }

    bool try_open(bool first)
    {
        unsigned idx = if_nametoindex(iface_.c_str());
        if (idx == 0) {
            if (first || !reported_down_) report_down("no such interface");
            return false;
        }
        fd_ = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
        if (fd_ < 0) {
            std::fprintf(stderr, "dexmond: %s: socket(PF_CAN): %s\n", iface_.c_str(), std::strerror(errno));
            return false;
        }
        can_filter flt[DXM_NUM_IDS];
        for (unsigned i = 0; i < DXM_NUM_IDS; ++i) {
            flt[i].can_id = dxm_protocol_ids[i];
            flt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        }
        can_err_mask_t err = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
        int off = 0, on = 1, rcv = rcvbuf_;
        bool ok = setopt(SOL_CAN_RAW, CAN_RAW_FILTER, flt, sizeof flt, "CAN_RAW_FILTER") &&
                  setopt(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err, sizeof err, "CAN_RAW_ERR_FILTER") &&
                  setopt(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof off, "CAN_RAW_RECV_OWN_MSGS") &&
                  setopt(SOL_CAN_RAW, CAN_RAW_LOOPBACK, &off, sizeof off, "CAN_RAW_LOOPBACK") &&
                  setopt(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS") &&
                  setopt(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL");
        if (ok && !setopt(SOL_SOCKET, SO_RCVBUFFORCE, &rcv, sizeof rcv, "SO_RCVBUFFORCE", true))
            setopt(SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv, "SO_RCVBUF");
        if (ok && first) report_rcvbuf();
        sockaddr_can addr{};
        addr.can_family = AF_CAN;
        addr.can_ifindex = int(idx);
        if (ok && bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
            std::fprintf(stderr, "dexmond: %s: bind: %s\n", iface_.c_str(), std::strerror(errno));
            ok = false;
        }
        if (ok && !link_up()) {
            if (first || !reported_down_) report_down("interface is down");
            ok = false;
        }
        if (!ok) {
            close_fd();
            return false;
        }
        if (!stats_.interface_up) stats_.interface_changed_us = wall_us();
        stats_.interface_up = true;
        reported_down_ = false;
        backoff_us_ = kBackoffMinUs;
        last_rx_mono_us_ = last_check_mono_us_ = mono_us();
        drained_us_ = wall_us();
        backlog_ = false;
        if (first)
            std::fprintf(stderr, "dexmond: %s: listening (listen-only, %d ids filtered)\n", iface_.c_str(),
                         DXM_NUM_IDS);
        return true;
    }

    // The kernel keeps twice the size asked for (its bookkeeping); less means rmem_max capped it.
    void report_rcvbuf()
    {
        int got = 0;
        socklen_t len = sizeof got;
        if (getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &got, &len) != 0 || got / 2 >= rcvbuf_) return;
        std::fprintf(stderr,
                     "dexmond: %s: receive buffer %d KiB of the %d KiB asked (live.rcvbuf_mb): raise "
                     "net.core.rmem_max or give dexmond CAP_NET_ADMIN (host/README.md \"Live options\")\n",
                     iface_.c_str(), got / 2 / 1024, rcvbuf_ / 1024);
    }

    bool link_up()
    {
        ifreq ifr{};
        std::strncpy(ifr.ifr_name, iface_.c_str(), IFNAMSIZ - 1);
        if (ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0) return false;
        return ifr.ifr_flags & IFF_UP;
    }

    // Once a second without traffic: is the link still up?
    void idle_check()
    {
        int64_t now = mono_us();
        if (now - last_check_mono_us_ < 1000000) return;
        last_check_mono_us_ = now;
        if (if_nametoindex(iface_.c_str()) == 0)
            link_lost("interface gone");
        else if (!link_up())
            link_lost("interface down");
    }

    void report_down(const char* why)
    {
        if (stats_.interface_up) stats_.interface_changed_us = wall_us();
        stats_.interface_up = false;
        reported_down_ = true;
        std::fprintf(stderr, "dexmond: %s: %s; retrying with backoff\n", iface_.c_str(), why);
    }

    void link_lost(const char* why)
    {
        lost_why_ = nullptr;
        close_fd();
        report_down(why);
        backoff_us_ = kBackoffMinUs;
        schedule_retry();
    }

    void schedule_retry()
    {
        retry_at_us_ = mono_us() + backoff_us_;
        backoff_us_ = backoff_us_ * 2 > kBackoffMaxUs ? kBackoffMaxUs : backoff_us_ * 2;
    }

    void close_fd()
    {
        if (fd_ >= 0) {
            close(fd_);
            fd_ = -1;
            drops_base_ = stats_.kernel_drops;
        }
    }

    std::string iface_, name_;
    int rcvbuf_; // SO_RCVBUF(FORCE) asked for, bytes
    int fd_ = -1;
    SourceStats stats_;
    int64_t drops_base_ = 0;
    int64_t backoff_us_ = kBackoffMinUs, retry_at_us_ = 0;
    int64_t last_rx_mono_us_ = 0, last_check_mono_us_ = 0;
    bool reported_down_ = false;
    const char* lost_why_ = nullptr;           // the link is lost: the socket's queue is read, then closed
    bool backlog_ = false;                     // the last recvmmsg filled its batch: more may be queued
    int64_t last_rx_us_ = 0;                   // newest rx time delivered (kernel stamp, corrected), us since epoch
    util::LogThrottle fault_log_{20, 1000000}; // timestamp fault lines, by kernel stamp time
    int64_t drained_us_ = 0;                   // wall time (corrected) the socket was last seen empty, us since epoch
    RealtimeSteps steps_;                      // steps of the system clock, bridged
    ClockGuard guard_{false};                  // between the kernel stamps and the core (steps: steps_'s)
    int64_t pushed_ = 0;                       // frames pushed into guard_ (its events name them by number)
    mmsghdr msgs_[kBatch] = {};
    iovec iov_[kBatch] = {};
    can_frame frames_[kBatch] = {};
    alignas(cmsghdr) char ctrl_[kBatch][CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t)) + 64] = {};
};

} // namespace

std::unique_ptr<FrameSource> open_socketcan(const std::string& iface, double rcvbuf_mb)
{
    if (iface.empty() || iface.size() >= IFNAMSIZ)
        throw std::invalid_argument("--iface: '" + iface + "' is not an interface name (1.." +
                                    std::to_string(IFNAMSIZ - 1) + " characters)");
    return std::make_unique<SocketCanSource>(iface, int(rcvbuf_mb * 1048576));
}

} // namespace dexmon::can
