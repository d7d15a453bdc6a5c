// dexmond: live dynamic dexterity of the deep-sea arm from its CAN bus (or a candump log),
// published on LCM with ISA-18.2 alarms. The I/O edge around daemon::Core.
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <time.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

#include "dexmon/adapter/make_adapter.hpp"
#include "dexmon/can/candump_log.hpp"
#include "dexmon/can/socketcan_source.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon/daemon/evaluator_model.hpp"
#include "dexmon/model/arm_model.hpp"
#include "dexmon/publish/lcm_publisher.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmond_ops.hpp"

// debian/changelog's version (pkg/build.mk).
#ifndef DEXMON_VERSION
#error "DEXMON_VERSION is not defined (pkg/build.mk passes it)"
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

// The core's events on stderr at their bus time (a frame's receive time, a replay's log time),
// to the microsecond a record's utime has: "dexmond: bus 2025-12-06T05:47:26.576058Z: alarm
// WARNING [UNACKED] ...". A stack buffer: the core thread logs without allocating.
class StderrLog final : public dexmon::daemon::LogPort {
public:
    void event(int64_t t_us, const char* text) noexcept override
    {
        char t[dexmon::util::kUtcIsoSize];
        std::fprintf(stderr, "dexmond: bus %s: %s\n", dexmon::util::utc_iso8601(t_us, t, 6), text);
    }
};

// The wall clock for the lines of start, SIGHUP and stop: "2026-12-24T18:40:01.123Z".
struct WallTime {
    char text[dexmon::util::kUtcIsoSize];
    WallTime() noexcept { dexmon::util::utc_iso8601(dexmon::util::realtime_us(), text, 3); }
};

using dexmon::util::mono_ns;
using dexmon::util::realtime_us;

const char kUsage[] = "usage: dexmond (--iface IFACE | --replay FILE [--speed X | --fast] [--exit-at-end])\n"
                      "               [--config YAML] [--lcm-url URL] [--record FILE.lcmlog]\n"
                      "               [--journal DB] [--keys-file FILE]\n"
                      "\n"
                      "Reads the arm's CAN bus (listen-only) or a candump -l log (plain or .gz), groups the\n"
                      "frames into SYNC sample sets, evaluates the dynamic dexterity (Bai et al. 2022) and\n"
                      "publishes on LCM: <prefix>JOINT_STATE, <prefix>DEXTERITY, <prefix>STATUS (1 Hz),\n"
                      "<prefix>ALARM (on every change); operator commands on <prefix>ALARM_COMMAND (HMAC-\n"
                      "SHA256, `dexmon alarm`), unauthenticated acknowledgements on <prefix>ALARM_ACK only if\n"
                      "commands.legacy_ack. The prefix is publish.channel_prefix of the YAML (default DEXMON_).\n"
                      "Alarm changes, commands, loads, start and stop go to the journal (journal.path).\n"
                      "\n"
                      "  --iface IFACE   SocketCAN interface, e.g. vcan0; reopened with backoff when it goes down\n"
                      "  --replay FILE   candump -l log (a regular file, or - for stdin; plain or gzip): the lines\n"
                      "                  can-utils and python-can write; time is the frames' timestamps, a lone\n"
                      "                  bad stamp or a step of the logging clock guarded. Vector ASC/BLF, PEAK\n"
                      "                  TRC and the other logs python-can reads: convert them first with\n"
                      "                  python -m can.logconvert X.blf X.log (pip install python-can)\n"
                      "  --speed X       replay at X times real time (default 1)\n"
                      "  --fast          replay as fast as possible (same messages and alarms as real time)\n"
                      "  --exit-at-end   stop at the end of the replay (after a final STATUS)\n"
                      "  --config YAML   configuration (default: " DEXMON_CONFIG_DEFAULT_HELP ")\n"
                      "  --lcm-url URL   LCM provider URL (default: $LCM_DEFAULT_URL, else LCM's default)\n"
                      "  --record FILE   also write every published message into this LCM event log (the\n"
                      "                  YAML's record.path; its split_mb/rotate apply; flushed each 0.5 s)\n"
                      "  --journal DB    the alarm journal, in place of the YAML's journal.path\n"
                      "  --keys-file FILE\n"
                      "                  the operators' keys, in place of the YAML's commands.keys_file\n"
                      "                  (dexmond.service gives both; the shipped YAML has neither)\n"
                      "  --help          this text\n"
                      "  --version       the version and the default configuration\n"
                      "\n"
                      "Signals: SIGTERM/SIGINT stop cleanly (a final STATUS is published); SIGHUP reloads the\n"
                      "configuration, keeping the old one if the new one does not validate.\n"
                      "Each option at most once, none with an empty value.\n"
                      "Exit status: 0 stopped, 2 bad arguments or configuration, 1 runtime failure (a replay\n"
                      "log that could not be read to its end, or is not a candump log: no frame in its first\n"
                      "100 lines; dexmond stops at its end, with or without --exit-at-end).\n";

struct Args {
    std::string iface, replay, config = dexmon::install::default_config(), lcm_url, record, journal, keys_file;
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
    std::set<std::string> seen;
    for (int i = 1; i < argc; ++i) {
        std::string k = argv[i];
        if (!seen.insert(k).second) usage_error(k + " given twice (each option at most once)");
        auto value = [&](const char* name) -> std::string {
            if (i + 1 >= argc) usage_error(std::string(name) + " needs a value");
            const std::string v = argv[++i];
            if (v.empty()) usage_error(std::string(name) + ": empty value");
            return v;
        };
        if (k == "--help" || k == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (k == "--version") {
            std::printf("dexmond %s\ndefault configuration: %s\n", DEXMON_VERSION,
                        dexmon::install::default_config().c_str());
            std::exit(0);
        } else if (k == "--iface") {
            a.iface = value("--iface");
        } else if (k == "--replay") {
            a.replay = value("--replay");
        } else if (k == "--speed") {
            std::string v = value("--speed");
            char* end = nullptr;
            a.speed = std::strtod(v.c_str(), &end);
            if (!end || *end || !(a.speed > 0) || a.speed > 1e6)
                usage_error("--speed: '" + v + "' is not a number in (0, 1e6]");
            a.speed_set = true;
        } else if (k == "--fast") {
            a.fast = true;
        } else if (k == "--exit-at-end") {
            a.exit_at_end = true;
        } else if (k == "--config") {
            a.config = value("--config");
        } else if (k == "--lcm-url") {
            a.lcm_url = value("--lcm-url");
        } else if (k == "--record") {
            a.record = value("--record");
        } else if (k == "--journal") {
            a.journal = value("--journal");
        } else if (k == "--keys-file") {
            a.keys_file = value("--keys-file");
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

// The YAML, with --journal and --keys-file in place of its journal.path and commands.keys_file.
dexmon::Config load(const Args& a)
{
    dexmon::Config c = dexmon::load_config(a.config);
    if (!a.journal.empty()) c.journal.path = a.journal;
    if (!a.keys_file.empty()) c.commands.keys_file = a.keys_file;
    return c;
}

// A start-up step's error: the message and the exit status (2 configuration or arguments,
// 1 runtime).
struct StartError {
    std::string what;
    int status;
};

void install_signals()
{
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; // no SA_RESTART: poll/nanosleep return early
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGHUP, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);
}

std::unique_ptr<dexmon::can::FrameSource> open_source(const Args& args, const dexmon::Config& cfg)
{
    if (!args.iface.empty()) return dexmon::can::open_socketcan(args.iface, cfg.live.rcvbuf_mb);
    dexmon::can::ReplayOptions opt;
    opt.fast = args.fast;
    opt.speed = args.speed;
    return dexmon::can::open_candump_log(args.replay, opt);
}

// Everything dexmond runs with, made in the order of the members: configuration and model,
// the CAN source, the record and the LCM publisher, the core and its operations.
class Daemon {
public:
    explicit Daemon(const Args& a) : args_(a), live_(!a.iface.empty()) {}

    void start()
    {
        try {
            cfg_ = load(args_);
            model_ = dexmon::load_arm_model(cfg_.urdf_path, cfg_);
            src_ = open_source(args_, cfg_);
        } catch (const std::exception& e) {
            throw StartError{e.what(), 2};
        }
        open_publisher();
        evaluator_ = std::make_unique<dexmon::daemon::EvaluatorModel>(model_, cfg_);
        try { // the core's input adapter reads the files bus.protocol names (DCFs)
            core_ = std::make_unique<dexmon::daemon::Core>(cfg_, *evaluator_, *pub_, log_, src_->name(), latency(),
                                                           mono_ns);
        } catch (const std::exception& e) {
            throw StartError{e.what(), 2};
        }
        ops_ = std::make_unique<dexmond::Operations>(*core_);
        try {
            ops_->start(cfg_, args_.config, src_->name(), realtime_us());
        } catch (const std::exception& e) {
            throw StartError{e.what(), 2};
        }
        if (live_) live_path(cfg_.live);
        std::fprintf(stderr,
                     "dexmond: %s: started: dexmond %s, source %s, config %s, oil %s, LCM %s, channels %s*%s%s\n",
                     WallTime().text, DEXMON_VERSION, src_->name().c_str(), args_.config.c_str(), cfg_.oil.c_str(),
                     args_.lcm_url.empty() ? "(default)" : args_.lcm_url.c_str(), cfg_.publish.channel_prefix.c_str(),
                     rec_ ? ", recording to " : "", rec_ ? rec_->current_path().c_str() : "");
    }

    // Frames in, deadlines, operators' commands and the publisher's turn, until a signal or
    // the end of a replay.
    void run()
    {
        static dexmon::can::Frame frames[dexmon::can::kMaxBatch];
        while (!g_stop) {
            int timeout_ms = 20;
            const int64_t now = src_->now_us(), next = core_->next_deadline_us();
            if (next > now && next - now < 20000) timeout_ms = int((next - now) / 1000) + 1;
            const size_t n = src_->next_batch(frames, dexmon::can::kMaxBatch, timeout_ms);
            core_->set_source_stats(src_->stats());
            // a full batch (live or replay): more input waits, so this turn's messages go
            // through the LCM thread's ring, not inline
            pub_->set_backlog(n >= dexmon::can::kLiveBatch);
            for (size_t i = 0; i < n; ++i) core_->on_frame(frames[i]);
            // a replay ends at its last frame's time (not the wall clock), so the final STATUS
            // is the same at any speed; one that could not be read to its end stops here too
            if (replay_done()) break;
            core_->advance(src_->now_us());
            pub_->poll_incoming();
            ops_->turn(*pub_, live_, src_->now_us()); // acks, commands, the journal's upkeep
            pub_->flush();
            if (g_reload) {
                g_reload = 0;
                reload();
            }
        }
    }

    // The final STATUS, the journal's stop, the summary line; the exit status.
    int stop()
    {
        core_->set_source_stats(src_->stats());
        const int64_t end = replay_done() ? core_->now_us() : src_->now_us();
        // the reason in a buffer: nothing allocates between the last frame and the final STATUS
        // (the publisher's thread may send it a little later)
        char how_text[96];
        std::snprintf(how_text, sizeof how_text, "%s%s", g_stop ? "by " : "at the end of the replay",
                      g_stop ? strsignal(int(g_stop)) : "");
        const char* how = how_text;
        core_->advance(end);
        core_->publish_status(end);
        ops_->stop(end, how);
        const auto& st = src_->stats();
        std::fprintf(stderr,
                     "dexmond: %s: stopped %s: %" PRId64 " frames, %" PRId64 " sample sets (%" PRId64
                     " partial), %" PRId64 " evaluations, %" PRId64 " malformed lines, %" PRId64
                     " kernel drops, %" PRId64 " late frames, %" PRId64 " waits for LCM, %" PRId64
                     " timestamp faults, %" PRId64 " clock steps, final STATUS published\n",
                     WallTime().text, how, st.frames_read, core_->assembler().sets(), core_->assembler().partial_sets(),
                     core_->evaluations(), st.malformed_lines, st.kernel_drops, core_->late_frames(),
                     pub_->ring_full_waits(), st.timestamp_faults, st.clock_steps);
        if (st.read_errors) { // a batch user must not take a replay cut short for a finished one
            std::fprintf(stderr, "dexmond: %s could not be read to its end (the error above): exit 1\n",
                         args_.replay.c_str());
            return 1;
        }
        return 0;
    }

private:
    // The live options (live.realtime_priority, live.mlockall), once the helper threads run at
    // the default priority: the main thread (it reads the bus) under SCHED_FIFO, every page of
    // dexmond locked. Without the privilege each is one stderr line, and dexmond runs on.
    static void live_path(const dexmon::LiveConfig& l)
    {
        if (l.realtime_priority > 0) {
            sched_param p{};
            p.sched_priority = l.realtime_priority;
            const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
            std::fprintf(stderr, "dexmond: live.realtime_priority: SCHED_FIFO %d%s%s%s\n", l.realtime_priority,
                         e ? " refused: " : "", e ? std::strerror(e) : "",
                         e ? " (needs CAP_SYS_NICE or LimitRTPRIO, and no RestrictRealtime=yes)" : "");
        }
        if (l.mlockall) {
            const bool ok = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
            std::fprintf(stderr, "dexmond: live.mlockall: %s%s%s\n",
                         ok ? "memory locked" : "refused: ", ok ? "" : std::strerror(errno),
                         ok ? "" : " (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)");
        }
    }

    // Latency from kernel rx timestamps means something only on a live bus.
    dexmon::publish::LatencyWindow* latency() { return live_ ? &latency_ : nullptr; }

    bool replay_done() const
    {
        const auto& st = src_->stats();
        return st.at_end && (args_.exit_at_end || st.read_errors);
    }

    // The record (--record or the YAML's record section) outlives the publisher that writes it.
    void open_publisher()
    {
        try {
            dexmon::publish::RecordOptions ro;
            ro.path = args_.record.empty() ? cfg_.record.path : args_.record;
            ro.split_mb = cfg_.record.split_mb;
            ro.rotate = cfg_.record.rotate;
            if (!ro.path.empty()) rec_ = std::make_unique<dexmon::publish::Recorder>(ro);
            pub_ = std::make_unique<dexmon::publish::LcmPublisher>(args_.lcm_url, cfg_.publish.channel_prefix,
                                                                   latency(), rec_.get());
        } catch (const std::exception& e) {
            throw StartError{e.what(), 1};
        }
    }

    // SIGHUP: the new file replaces the running configuration only once it validates whole.
    void reload()
    {
        try {
            dexmon::Config c = load(args_);
            if (!dexmon::adapter::same_adapter(c, cfg_))
                throw std::runtime_error("bus.protocol, bus.canopen, bus.dbc and bus.signal_map apply at start "
                                         "(restart dexmond to read the bus another way)");
            dexmon::ArmModel m = dexmon::load_arm_model(c.urdf_path, c);
            evaluator_->reset(m, c);
            core_->reload(c);
            pub_->set_prefix(c.publish.channel_prefix);
            const std::string keys = ops_->reload(c, args_.config, core_->now_us());
            if (!keys.empty())
                std::fprintf(stderr, "dexmond: %s: SIGHUP: %s; keeping the previous keys\n", WallTime().text,
                             keys.c_str());
            cfg_ = c;
            std::fprintf(stderr, "dexmond: %s: SIGHUP: configuration %s reloaded (oil %s, channels %s*)\n",
                         WallTime().text, args_.config.c_str(), cfg_.oil.c_str(), cfg_.publish.channel_prefix.c_str());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "dexmond: %s: SIGHUP: %s; keeping the previous configuration\n", WallTime().text,
                         e.what());
        }
    }

    const Args args_;
    const bool live_;
    dexmon::Config cfg_;
    dexmon::ArmModel model_;
    std::unique_ptr<dexmon::can::FrameSource> src_;
    dexmon::publish::LatencyWindow latency_;
    std::unique_ptr<dexmon::publish::Recorder> rec_;
    std::unique_ptr<dexmon::publish::LcmPublisher> pub_;
    std::unique_ptr<dexmon::daemon::EvaluatorModel> evaluator_;
    StderrLog log_;
    std::unique_ptr<dexmon::daemon::Core> core_;
    std::unique_ptr<dexmond::Operations> ops_;
};

} // namespace

// No core dump, no ptrace or /proc/PID/mem of dexmond by its own user: its memory holds the
// operators' keys (the unit also says LimitCORE=0; this holds outside systemd too).
static void no_core_dumps()
{
    const rlimit none{0, 0};
    setrlimit(RLIMIT_CORE, &none);
    prctl(PR_SET_DUMPABLE, 0, 0, 0, 0);
}

int main(int argc, char** argv)
{
    no_core_dumps();
    Daemon d(parse_args(argc, argv));
    install_signals(); // a stop or reload asked for during the start waits for the loop
    try {
        d.start();
    } catch (const StartError& e) {
        std::fprintf(stderr, "dexmond: %s\n", e.what.c_str());
        return e.status;
    }
    d.run();
    return d.stop();
}
