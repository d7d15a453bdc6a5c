// The keys file: owner and mode checks on the open descriptor, strict line format (keys_file.hpp).
#include "dexmon/command/keys_file.hpp"

#include <fcntl.h>
#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace dexmon::command {
namespace {

[[noreturn]] void fail(const std::string& what) { throw KeyFileError(what); }

std::string mode_text(mode_t m)
{
    char b[8];
    std::snprintf(b, sizeof b, "%04o", unsigned(m & 07777));
    return b;
}

// A std::string whose bytes are wiped when it goes (it holds keys in hex).
struct Secret {
    std::string s;
    ~Secret() { OPENSSL_cleanse(&s[0], s.size()); }
};

// The whole file, after checking it is ours alone: opened without blocking (a FIFO is refused
// before anything waits for a writer) and without following a symbolic link.
void read_private(const std::string& path, std::string& text)
{
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) fail(path + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        fail(path + ": not a regular file");
    }
    std::string why;
    if (st.st_mode & 077)
        why =
            path + ": readable or writable by group or others (mode " + mode_text(st.st_mode) + "): chmod 600 " + path;
    else if (st.st_uid != geteuid())
        why = path + ": owned by uid " + std::to_string(st.st_uid) + ", not by this process's user (uid " +
              std::to_string(geteuid()) + ")";
    if (why.empty() && st.st_size > (off_t(1) << 20)) why = path + ": larger than 1 MiB";
    if (why.empty()) {
        text.resize(size_t(st.st_size));
        size_t at = 0;
        while (at < text.size()) {
            const ssize_t n = read(fd, &text[at], text.size() - at);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            at += size_t(n);
        }
        text.resize(at);
    }
    close(fd);
    if (!why.empty()) fail(why);
}

int hex_digit(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

bool from_hex(const std::string& h, uint8_t* out, size_t n)
{
    if (h.size() != 2 * n) return false;
    for (size_t i = 0; i < n; ++i) {
        const int a = hex_digit(h[2 * i]), b = hex_digit(h[2 * i + 1]);
        if (a < 0 || b < 0) return false;
        out[i] = uint8_t(a << 4 | b);
    }
    return true;
}

bool all_hex(const std::string& s)
{
    for (char c : s)
        if (hex_digit(c) < 0) return false;
    return !s.empty();
}

// A key with fewer distinct byte values than this is refused: all zero, a repeated pattern,
// typed by hand. A random key has ~30; fewer than 12 has a probability below 1e-20.
constexpr int kMinDistinctBytes = 12;

int distinct_bytes(const uint8_t* k)
{
    bool seen[256] = {};
    int n = 0;
    for (size_t i = 0; i < kKeyBytes; ++i) n += !seen[k[i]], seen[k[i]] = true;
    return n;
}

// One line "OPERATOR HEXKEY [ROLE]" into k; "" if fine, else what is wrong. The message
// quotes nothing but a valid operator name or role: never a key, whatever field it is in.
std::string parse_line(const std::string& line, Key& k)
{
    std::istringstream in(line);
    Secret id, hex, role, extra;
    in >> id.s >> hex.s >> role.s >> extra.s;
    if (!valid_operator(id.s))
        return all_hex(id.s) && id.s.size() >= 32
                   ? "the first field looks like a key: the line is \"OPERATOR HEXKEY [ROLE]\""
                   : "the first field is not an operator name (1..31 of A-Z a-z 0-9 _ . @ -)";
    if (hex.s.empty()) return "no key after '" + id.s + "'";
    if (!extra.s.empty()) return "more than an operator, a key and a role";
    if (!from_hex(hex.s, k.key, kKeyBytes)) return "the key of '" + id.s + "' is not 64 hex digits";
    if (distinct_bytes(k.key) < kMinDistinctBytes)
        return "the key of '" + id.s + "' is all zero or of too few distinct bytes: make one with dexmon keygen";
    if (role.s.empty() || role.s == "operator")
        k.role = Role::OPERATOR;
    else if (role.s == "engineer")
        k.role = Role::ENGINEER;
    else
        return "the role of '" + id.s + "' is not operator or engineer";
    set(k.operator_id, id.s.c_str());
    return "";
}

void write_all(int fd, const std::string& s, const std::string& path)
{
    size_t at = 0;
    while (at < s.size()) {
        const ssize_t n = write(fd, s.data() + at, s.size() - at);
        if (n <= 0) fail(path + ": write failed: " + std::strerror(errno));
        at += size_t(n);
    }
}

} // namespace

bool valid_operator(const std::string& id) noexcept
{
    return id.size() < kMaxOperator && id.find('\0') == std::string::npos && valid_operator_id(id.c_str());
}

KeySet load_keys(const std::string& path)
{
    Secret text, line;
    read_private(path, text.s);
    KeySet ks;
    std::istringstream in(text.s);
    for (int no = 1; std::getline(in, line.s); ++no) {
        const size_t start = line.s.find_first_not_of(" \t\r");
        if (start == std::string::npos || line.s[start] == '#') continue;
        if (ks.n == kMaxKeys) fail(path + ":" + std::to_string(no) + ": more than 64 operators");
        Key k;
        const std::string why = parse_line(line.s, k);
        if (!why.empty()) fail(path + ":" + std::to_string(no) + ": " + why);
        if (ks.find(k.operator_id)) fail(path + ":" + std::to_string(no) + ": '" + k.operator_id + "' again");
        ks.keys[size_t(ks.n++)] = k;
        OPENSSL_cleanse(&k, sizeof k);
    }
    // the stream's buffer held the file too
    Secret wipe{in.str()};
    in.str(std::string(wipe.s.size(), ' '));
    return ks;
}

std::string to_hex(const uint8_t* p, size_t n)
{
    static const char* d = "0123456789abcdef";
    std::string s;
    for (size_t i = 0; i < n; ++i) {
        s += d[p[i] >> 4];
        s += d[p[i] & 15];
    }
    return s;
}

std::string arm_id_or_machine(const std::string& configured)
{
    if (!configured.empty()) return configured;
    std::string id;
    const int fd = open("/etc/machine-id", O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    struct stat st {};
    if (fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        char buf[33] = {};
        const ssize_t n = read(fd, buf, 32);
        for (ssize_t i = 0; i < n && buf[i] > 0x20 && buf[i] < 0x7f; ++i) id += buf[i];
    }
    if (fd >= 0) close(fd);
    if (id.empty()) {
        char host[64] = {};
        if (gethostname(host, sizeof host - 1) == 0)
            for (const char* p = host; *p && *p > 0x20 && *p < 0x7f; ++p) id += *p;
    }
    return id.empty() ? "arm" : id;
}

// The folders of a key file that do not exist yet, made 0700 (a key's folder is its
// operator's alone: ~/.config/dexmon on a new account); the existing ones are left as they are.
static void make_parent_dirs(const std::string& path)
{
    for (size_t i = path.find('/', 1); i != std::string::npos; i = path.find('/', i + 1)) {
        const std::string dir = path.substr(0, i);
        if (mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
            fail(dir + ": cannot create the key's folder: " + std::strerror(errno));
    }
}

void make_key(const std::string& operator_id, const std::string& out, const std::string& keys_file, Role role)
{
    if (!valid_operator(operator_id))
        fail("'" + operator_id + "' is not an operator name (1..31 of A-Z a-z 0-9 _ . @ -)");
    bool append_new = false;
    if (!keys_file.empty()) {
        struct stat st {};
        if (stat(keys_file.c_str(), &st) == 0) {
            if (load_keys(keys_file).find(operator_id.c_str()))
                fail(keys_file + ": already has a key for '" + operator_id + "'");
        } else {
            append_new = true;
        }
    }
    uint8_t key[kKeyBytes];
    do
        if (RAND_bytes(key, int(kKeyBytes)) != 1) fail("RAND_bytes failed: no key made");
    while (distinct_bytes(key) < kMinDistinctBytes);
    Secret line{operator_id + " " + to_hex(key, kKeyBytes) + (role == Role::ENGINEER ? " engineer\n" : "\n")};
    OPENSSL_cleanse(key, sizeof key);
    make_parent_dirs(out);
    const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (fd < 0) fail(out + ": cannot create: " + std::strerror(errno));
    write_all(fd, line.s, out);
    close(fd);
    if (!keys_file.empty()) {
        const int kf = open(keys_file.c_str(),
                            O_WRONLY | O_APPEND | O_CLOEXEC | O_NOFOLLOW | (append_new ? O_CREAT | O_EXCL : 0), 0600);
        if (kf < 0) fail(keys_file + ": cannot open for appending: " + std::strerror(errno));
        write_all(kf, line.s, keys_file);
        close(kf);
    }
}

} // namespace dexmon::command
