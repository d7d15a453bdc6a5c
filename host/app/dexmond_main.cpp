// dexmond: live dynamic dexterity of the deep-sea arm from its CAN bus (or a candump log),
// published on LCM with ISA-18.2 alarms. The I/O edge around daemon::Core.
#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "dexmon/can/candump_log.hpp"
#include "dexmon/can/socketcan_source.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon/model/arm_model.hpp"
#include "dexmon/publish/lcm_publisher.hpp"

#ifndef DEXMOND_CONFIG_DEFAULT
#define DEXMOND_CONFIG_DEFAULT "host/config/deepsea_arm.yaml"
#endif

namespace {

volatile sig_atomic_t g_stop = 0, g_reload = 0;
void on_signal(int sig)
{
    if (sig == SIGHUP)
        g_reload = 1;
    else
        g_stop = sig;
}

int64_t mono_ns()
{
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

const char kUsage[] =
    "usage: dexmond (--iface IFACE | --replay FILE [--speed X | --fast] [--exit-at-end])\n"
    "               [--config YAML] [--lcm-url URL]\n"
    "\n"
    "Reads the arm's CAN bus (listen-only) or a candump -l log (plain or .gz), groups the\n"
    "frames into SYNC sample sets, evaluates the dynamic dexterity (Bai et al. 2022) and\n"
    "publishes on LCM: <prefix>JOINT_STATE, <prefix>DEXTERITY, <prefix>STATUS (1 Hz),\n"
    "<prefix>ALARM (on every change); acknowledgements on <prefix>ALARM_ACK. The prefix\n"
    "is publish.channel_prefix of the YAML (default DEXMON_).\n"
    "\n"
    "  --iface IFACE   SocketCAN interface, e.g. vcan0; reopened with backoff when it goes down\n"
    "  --replay FILE   candump -l log; time is the frames' timestamps\n"
    "  --speed X       replay at X times real time (default 1)\n"
    "  --fast          replay as fast as possible (same messages and alarms as real time)\n"
    "  --exit-at-end   stop at the end of the replay (after a final STATUS)\n"
    "  --config YAML   configuration (default " DEXMOND_CONFIG_DEFAULT ")\n"
    "  --lcm-url URL   LCM provider URL (default: $LCM_DEFAULT_URL, else LCM's default)\n"
    "  --help          this text\n"
    "\n"
    "Signals: SIGTERM/SIGINT stop cleanly (a final STATUS is published); SIGHUP reloads the\n"
    "configuration, keeping the old one if the new one does not validate.\n"
    "Exit status: 0 stopped, 2 bad arguments or configuration, 1 runtime failure.\n";

struct Args {
    std::string iface, replay, config = DEXMOND_CONFIG_DEFAULT, lcm_url;
    double speed = 1.0;
    bool fast = false, speed_set = false, exit_at_end = false;
};

[[noreturn]] void usage_error(const std::string& msg)
{
    std::fprintf(stderr, "dexmond: %s\n%s", msg.c_str(), kUsage);
    std::exit(2);
}

Args parse_args(int argc, char** argv)
{
    Args a;
    for (int i = 1; i < argc; ++i) {
        std::string k = argv[i];
        auto value = [&](const char* name) -> std::string {
            if (i + 1 >= argc) usage_error(std::string(name) + " needs a value");
            return argv[++i];
        };
        if (k == "--help" || k == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (k == "--iface") {
            a.iface = value("--iface");
        } else if (k == "--replay") {
            a.replay = value("--replay");
        } else if (k == "--speed") {
            std::string v = value("--speed");
            char* end = nullptr;
            a.speed = std::strtod(v.c_str(), &end);
            if (!end || *end || !(a.speed > 0) || a.speed > 1e6) usage_error("--speed: '" + v + "' is not a number in (0, 1e6]");
            a.speed_set = true;
        } else if (k == "--fast") {
            a.fast = true;
        } else if (k == "--exit-at-end") {
            a.exit_at_end = true;
        } else if (k == "--config") {
            a.config = value("--config");
        } else if (k == "--lcm-url") {
            a.lcm_url = value("--lcm-url");
        } else {
            usage_error("unknown argument '" + k + "'");
        }
    }
    if (a.iface.empty() == a.replay.empty()) usage_error("give exactly one of --iface and --replay");
    if (!a.iface.empty() && (a.fast || a.speed_set || a.exit_at_end))
        usage_error("--speed, --fast and --exit-at-end are for --replay");
    if (a.fast && a.speed_set) usage_error("--speed and --fast exclude each other");
    return a;
}

} // namespace

int main(int argc, char** argv)
{
    Args args = parse_args(argc, argv);
    dexmon::Config cfg;
    dexmon::ArmModel model;
    try {
        cfg = dexmon::load_config(args.config);
        model = dexmon::load_arm_model(cfg.urdf_path, cfg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmond: %s\n", e.what());
        return 2;
    }
    std::unique_ptr<dexmon::can::FrameSource> src;
    try {
        if (!args.iface.empty()) {
            src = dexmon::can::open_socketcan(args.iface);
        } else {
            dexmon::can::ReplayOptions opt;
            opt.fast = args.fast;
            opt.speed = args.speed;
            src = dexmon::can::open_candump_log(args.replay, opt);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmond: %s\n", e.what());
        return 2;
    }

    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; // no SA_RESTART: poll/nanosleep return early
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGHUP, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);

    // Latency from kernel rx timestamps means something only on a live bus.
    dexmon::publish::LatencyWindow latency;
    const bool live = !args.iface.empty();
    dexmon::publish::LatencyWindow* lat = live ? &latency : nullptr;
    std::unique_ptr<dexmon::publish::LcmPublisher> pub;
    try {
        pub = std::make_unique<dexmon::publish::LcmPublisher>(args.lcm_url, cfg.publish.channel_prefix, lat);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmond: %s\n", e.what());
        return 1;
    }
    dexmon::daemon::Core core(cfg, model, *pub, src->name(), lat, mono_ns);
    std::fprintf(stderr, "dexmond: started: source %s, config %s, oil %s, LCM %s, channels %s*\n", src->name().c_str(),
                 args.config.c_str(), cfg.oil.c_str(), args.lcm_url.empty() ? "(default)" : args.lcm_url.c_str(),
                 cfg.publish.channel_prefix.c_str());

    static dexmon::can::Frame frames[256];
    while (!g_stop) {
        int timeout_ms = 20;
        int64_t now = src->now_us();
        int64_t next = core.next_deadline_us();
        if (next > now && next - now < 20000) timeout_ms = int((next - now) / 1000) + 1;
        size_t n = src->next_batch(frames, 256, timeout_ms);
        core.set_source_stats(src->stats());
        // a full batch (a live recvmmsg's 64 frames, a replay's 256): more input waits, so
        // this turn's messages go through the LCM thread's ring, not inline
        pub->set_backlog(n >= 64);
        for (size_t i = 0; i < n; ++i) core.on_frame(frames[i]);
        // a replay ends at its last frame's time (not the wall clock), so the final STATUS
        // is the same at any speed
        if (args.exit_at_end && src->stats().at_end) break;
        core.advance(src->now_us());
        if (pub->poll_incoming() > 0) {
            dexmon::publish::Ack a;
            // live: an ack takes effect at its receive time on the bus time line (after the
            // frames received before it); a replay applies it at once, at the log's time
            while (pub->pop_ack(a, live ? src->now_us() : INT64_MAX)) {
                int k = core.ack(a.code, a.instance, live ? a.recv_us : src->now_us());
                std::fprintf(stderr, "dexmond: ALARM_ACK code %d instance %d by '%s': %d alarm(s) acknowledged\n",
                             int(a.code), int(a.instance), a.operator_name, k);
            }
        }
        pub->flush();
        if (g_reload) {
            g_reload = 0;
            try {
                dexmon::Config c = dexmon::load_config(args.config);
                dexmon::ArmModel m = dexmon::load_arm_model(c.urdf_path, c);
                core.reload(c, m);
                pub->set_prefix(c.publish.channel_prefix);
                cfg = c;
                std::fprintf(stderr, "dexmond: SIGHUP: configuration %s reloaded (oil %s, channels %s*)\n",
                             args.config.c_str(), cfg.oil.c_str(), cfg.publish.channel_prefix.c_str());
            } catch (const std::exception& e) {
                std::fprintf(stderr, "dexmond: SIGHUP: %s; keeping the previous configuration\n", e.what());
            }
        }
    }
    core.set_source_stats(src->stats());
    int64_t end = args.exit_at_end && src->stats().at_end ? core.now_us() : src->now_us();
    core.advance(end);
    core.publish_status(end);
    const auto& st = src->stats();
    std::fprintf(stderr,
                 "dexmond: stopped%s%s: %" PRId64 " frames, %" PRId64 " sample sets (%" PRId64 " partial), %" PRId64
                 " evaluations, %" PRId64 " malformed lines, %" PRId64 " kernel drops, %" PRId64
                 " late frames, %" PRId64 " waits for LCM, final STATUS published\n",
                 g_stop ? " by " : "", g_stop ? strsignal(int(g_stop)) : " at the end of the replay", st.frames_read,
                 core.assembler().sets(), core.assembler().partial_sets(), core.evaluations(), st.malformed_lines,
                 st.kernel_drops, core.late_frames(), pub->ring_full_waits());
    return 0;
}
