// The replay log's text (log_input.hpp): poll + read, zlib's inflate over an arena, gzip
// members one after another.
#include "dexmon/can/log_input.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "dexmon/util/file_read.hpp"

namespace dexmon::can {

namespace {
// inflate's state (~7 KiB) and its 32 KiB window, with room to spare.
constexpr size_t kArenaBytes = size_t(64) << 10;
constexpr size_t kBlockBytes = size_t(64) << 10;
} // namespace

struct LogInput::State {
    enum class Codec { START, PLAIN, GZIP, MEMBER_END, DONE };
    int fd = -1, wake = -1;
    Codec codec = Codec::START;
    bool gzip = false, interrupted = false;
    const char* error = nullptr;
    uint64_t raw_bytes = 0; // bytes read from the file
    size_t start_have = 0;  // bytes read before the codec is known
    z_stream zs{};
    size_t arena_used = 0;
    alignas(16) unsigned char arena[kArenaBytes];
    unsigned char in[kBlockBytes];
    char out[kBlockBytes];

    static voidpf arena_alloc(voidpf opaque, uInt items, uInt size)
    {
        State* s = static_cast<State*>(opaque);
        const size_t n = (size_t(items) * size + 15) & ~size_t(15);
        if (n > kArenaBytes - s->arena_used) return Z_NULL;
        void* p = s->arena + s->arena_used;
        s->arena_used += n;
        return p;
    }
    static void arena_free(voidpf, voidpf) {}

    Read fail(const char* why)
    {
        if (!error) error = why;
        codec = Codec::DONE;
        return Read::END;
    }

    // Up to cap bytes of the file into buf (n), waiting for some if block.
    Read raw(unsigned char* buf, size_t cap, size_t& n, bool block)
    {
        n = 0;
        for (;;) {
            pollfd p[2] = {{fd, POLLIN, 0}, {wake, POLLIN, 0}};
            const int r = ::poll(p, 2, block ? -1 : 0);
            if (r < 0 && errno == EINTR) continue;
            if (r < 0) return fail(std::strerror(errno));
            if (p[1].revents) {
                interrupted = true;
                codec = Codec::DONE;
                return Read::END;
            }
            if (r == 0) return Read::WAIT;
            const ssize_t got = ::read(fd, buf, cap);
            if (got < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) {
                if (!block) return Read::WAIT;
                continue;
            }
            if (got < 0) return fail(std::strerror(errno));
            n = size_t(got);
            raw_bytes += n;
            return got == 0 ? Read::END : Read::TEXT;
        }
    }

    // The first bytes: gzip's magic or text.
    Read start(const char*& text, size_t& len, bool block)
    {
        while (start_have < 2) {
            size_t n;
            const Read r = raw(in + start_have, sizeof in - start_have, n, block);
            if (r == Read::WAIT) return r;
            if (r == Read::END) break;
            start_have += n;
        }
        if (error || interrupted || start_have == 0) {
            codec = Codec::DONE;
            return Read::END;
        }
        if (start_have >= 2 && in[0] == 0x1F && in[1] == 0x8B) {
            codec = Codec::GZIP;
            gzip = true;
            zs.next_in = in;
            zs.avail_in = uInt(start_have);
            return inflate_some(text, len, block);
        }
        codec = Codec::PLAIN;
        std::memcpy(out, in, start_have);
        text = out;
        len = start_have;
        return Read::TEXT;
    }

    // More of the file after the input not yet inflated.
    Read refill(bool block)
    {
        const size_t keep = zs.avail_in;
        std::memmove(in, zs.next_in, keep);
        size_t n = 0;
        const Read r = raw(in + keep, sizeof in - keep, n, block);
        zs.next_in = in;
        zs.avail_in = uInt(keep + n);
        if (r == Read::END && codec != Codec::DONE) { // the end of the file
            if (codec == Codec::GZIP) return fail("unexpected end of file");
            codec = Codec::DONE; // after a member: a clean end (a last byte alone is not a member)
        }
        return r;
    }

    // Another member after the last one's end, or the end (trailing bytes are ignored).
    void next_member()
    {
        if (zs.next_in[0] == 0x1F && zs.next_in[1] == 0x8B && inflateReset(&zs) == Z_OK)
            codec = Codec::GZIP;
        else
            codec = Codec::DONE;
    }

    // Inflated text into out: as much as there is input for (waiting for some if block and
    // none is ready yet).
    Read inflate_some(const char*& text, size_t& len, bool block)
    {
        zs.next_out = reinterpret_cast<Bytef*>(out);
        zs.avail_out = uInt(sizeof out);
        while (zs.avail_out > 0 && codec != Codec::DONE) {
            if (zs.avail_in == 0 || (codec == Codec::MEMBER_END && zs.avail_in < 2)) {
                if (zs.avail_out < sizeof out) break; // hand over the text first
                const Read r = refill(block);
                if (r == Read::WAIT) return r;
                continue;
            }
            if (codec == Codec::MEMBER_END) {
                next_member();
                continue;
            }
            const uInt in_before = zs.avail_in, out_before = zs.avail_out;
            const int ret = inflate(&zs, Z_NO_FLUSH);
            if (ret == Z_STREAM_END)
                codec = Codec::MEMBER_END;
            else if ((ret != Z_OK && ret != Z_BUF_ERROR) || (zs.avail_in == in_before && zs.avail_out == out_before))
                fail(zs.msg ? zs.msg : "corrupt data");
        }
        text = out;
        len = sizeof out - zs.avail_out;
        return len ? Read::TEXT : Read::END;
    }
};

LogInput::LogInput(const std::string& path) : st_(new State)
{
    // "-" is stdin (a pipe: zcat dive.log.gz | dexmond --replay -); anything else must be a
    // regular file (util/file_read.hpp): a device or FIFO never ends, a directory never reads
    st_->fd = path == "-" ? ::dup(0) : util::open_regular<std::runtime_error>(path, util::kCandumpLog);
    if (st_->fd < 0)
        throw std::runtime_error("stdin: cannot read the replay log: " + std::string(std::strerror(errno)));
    st_->wake = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    st_->zs.zalloc = State::arena_alloc;
    st_->zs.zfree = State::arena_free;
    st_->zs.opaque = st_.get();
    if (st_->wake < 0 || inflateInit2(&st_->zs, 16 + MAX_WBITS) != Z_OK) {
        const std::string why = st_->wake < 0 ? std::strerror(errno) : "zlib";
        ::close(st_->fd);
        if (st_->wake >= 0) ::close(st_->wake);
        throw std::runtime_error(path + ": cannot open the replay log (" + why + ")");
    }
}

LogInput::~LogInput()
{
    inflateEnd(&st_->zs);
    ::close(st_->fd);
    ::close(st_->wake);
}

LogInput::Read LogInput::read(const char*& text, size_t& len, bool block) noexcept
{
    len = 0;
    switch (st_->codec) {
    case State::Codec::START: return st_->start(text, len, block);
    case State::Codec::PLAIN: {
        size_t n;
        const Read r = st_->raw(reinterpret_cast<unsigned char*>(st_->out), sizeof st_->out, n, block);
        if (r == Read::END) st_->codec = State::Codec::DONE;
        text = st_->out;
        len = n;
        return r;
    }
    case State::Codec::GZIP:
    case State::Codec::MEMBER_END: return st_->inflate_some(text, len, block);
    case State::Codec::DONE: break;
    }
    return Read::END;
}

void LogInput::interrupt() noexcept
{
    const uint64_t one = 1;
    if (::write(st_->wake, &one, sizeof one) < 0) { /* the counter is already set */
    }
}

bool LogInput::gzip() const noexcept { return st_->gzip; }
const char* LogInput::error() const noexcept { return st_->error; }
uint64_t LogInput::file_offset() const noexcept { return st_->raw_bytes - (st_->gzip ? st_->zs.avail_in : 0); }

} // namespace dexmon::can
