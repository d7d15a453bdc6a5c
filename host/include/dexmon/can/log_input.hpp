// The replay log's bytes as text: a regular file or stdin, gzip inflated, read as they come
// and interruptible from another thread (what the replay's reader thread reads, log_reader.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace dexmon::can {

// Reading: poll the input and an eventfd together, then read what the input has, so a read
// never waits for a full block (a pipe's lines come through as they arrive) and interrupt()
// ends any wait at once. The first two bytes decide: 1F 8B is gzip (zlib's inflate, members
// one after another; bytes after the last member are ignored, as gzip and zlib's gzread do),
// anything else is text as it is. zlib's memory comes from an arena inside the object: no
// heap allocation after the constructor. Not thread-safe but for interrupt().
class LogInput {
public:
    enum class Read {
        TEXT, // text in [text, text + len), valid until the next call
        WAIT, // nothing now (block false only)
        END,  // the end of the input, a read error (error()) or interrupt()
    };
    // FILE (a regular file: util/file_read.hpp) or "-" (stdin, a duplicate of fd 0); throws
    // std::runtime_error naming the file when it cannot be opened.
    explicit LogInput(const std::string& path);
    ~LogInput();
    LogInput(const LogInput&) = delete;
    LogInput& operator=(const LogInput&) = delete;

    Read read(const char*& text, size_t& len, bool block) noexcept;
    // From any thread: the wait in progress, and every read after, end (END).
    void interrupt() noexcept;

    bool gzip() const noexcept;
    // Why the input could not be read to its end ("unexpected end of file", zlib's message for
    // corrupt data, strerror), or nullptr.
    const char* error() const noexcept;
    // Bytes of the file consumed so far (read and, for a gzip, inflated).
    uint64_t file_offset() const noexcept;

private:
    struct State;
    std::unique_ptr<State> st_;
};

} // namespace dexmon::can
