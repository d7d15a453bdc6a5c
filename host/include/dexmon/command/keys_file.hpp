// The operators' HMAC keys on disk: a file only its owner (dexmond's user, or the operator) may
// read, one "OPERATOR HEXKEY [ROLE]" a line. The edge around command::KeySet; throws naming
// file:line and what is wrong, never quoting a key.
//
// Example file (mode 0600):
//   # dexmond operator keys
//   alice 5f0c...e1            (64 hex digits: a 32-byte HMAC-SHA256 key; role operator)
//   bob   9a41...07 engineer   (may also put alarms out of service)
// load_keys -> KeySet{alice, bob}; a 0640 file -> KeyFileError "FILE: readable by group or others
// (mode 0640): chmod 600 FILE"; "alice 12" -> "FILE:2: the key of 'alice' is not 64 hex digits";
// a line holding only a key -> "FILE:2: the first field looks like a key: ...".
#pragma once
#include <stdexcept>
#include <string>

#include "dexmon/command/command.hpp"

namespace dexmon::command {

class KeyFileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Operator names: 1..31 of [A-Za-z0-9_.@-].
bool valid_operator(const std::string& id) noexcept;

// Reads a keys file: a regular file (not a FIFO, device or link: refused before any read)
// owned by this process's effective user with no group or other permission bits; '#' comments
// and blank lines; at most kMaxKeys operators, each once; ROLE operator (the default) or
// engineer; a key of fewer than 12 distinct byte values (all zero, a pattern) is refused. The
// text read is wiped (OPENSSL_cleanse) before it is freed.
KeySet load_keys(const std::string& path);

// A new random key for `operator_id` (OpenSSL RAND_bytes) written to `out` (created, mode 0600,
// never overwritten) and, if keys_file is not empty, appended to it (created 0600 if missing,
// else it must pass load_keys and not name the operator yet), with its role.
void make_key(const std::string& operator_id, const std::string& out, const std::string& keys_file,
              Role role = Role::OPERATOR);

std::string to_hex(const uint8_t* p, size_t n);

// commands.arm_id, or when it is "" this machine's: the first 32 characters of /etc/machine-id
// (systemd's), else the host name, else "arm". Where dexmond and `dexmon alarm` run on two
// machines, both must name the arm (the YAML's commands.arm_id, or --arm).
std::string arm_id_or_machine(const std::string& configured);

} // namespace dexmon::command
