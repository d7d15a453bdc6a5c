// A CANopen node's object dictionary as its EDS or DCF (CiA 306, an INI file) gives it: the
// values of its objects, its node id, and its TPDOs (COB-ID, transmission type, mapped objects).
//
// Read: sections "[6064]" / "[1800sub1]" (hex index, "sub" + hex sub-index), keys DataType,
// ParameterValue (a DCF's configured value) before DefaultValue, "$NODEID" in a value (CiA 306:
// "$NODEID+0x180" is the node id plus 0x180), [DeviceComissioning] NodeID. Numbers are
// decimal, 0x-hex or 0-octal. TPDO k (1..512): 0x1800+k-1 sub 1 COB-ID (bit 31: not valid,
// not used), sub 2 transmission type; 0x1A00+k-1 sub 0 the count, subs 1.. the mapped objects
// (0xIIIISSLL: index, sub-index, length in bits), laid out from bit 0 of the payload, least
// significant byte first. Every error is a ConfigError "FILE:LINE: what is wrong", e.g.
//   "drive.dcf:203: [1A00sub2]: DefaultValue '0x6064002' maps 2 bits of 0x6064sub0 (INTEGER32 has 32)"
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "dexmon/util/file_read.hpp"

namespace dexmon::adapter {

inline constexpr util::FileKind kCanopenFile{"CANopen EDS/DCF file", uint64_t(4) << 20}; // 4 MiB

struct OdObject {
    uint16_t datatype = 0; // CiA 301 data type (0x0003 INTEGER16, 0x0007 UNSIGNED32, ...)
    std::string value;     // ParameterValue, else DefaultValue ("" when neither)
    int line = 0;          // of its section
};

// One object mapped into a PDO: where it is in the payload and how to read it.
struct PdoEntry {
    uint16_t index = 0;
    uint8_t sub = 0;
    uint8_t bits = 0;    // 1..64
    uint16_t offset = 0; // first bit in the payload
    bool is_signed = false;
    bool is_float = false; // REAL32 (bits 32) or REAL64 (bits 64)
};

struct Tpdo {
    int number = 0; // 1..512
    uint32_t cob_id = 0;
    uint8_t transmission = 0; // 0 acyclic synchronous, 1..240 every n-th SYNC, 254/255 event
    std::vector<PdoEntry> map;
    int bytes = 0; // the payload the mapping needs
    bool synchronous() const { return transmission <= 240; }
};

class ObjectDictionary {
public:
    // Reads `path`; node_id 0: the file's [DeviceComissioning] NodeID (an error if none).
    ObjectDictionary(const std::string& path, int node_id);
    int node_id() const { return node_id_; }
    const std::string& path() const { return path_; }
    bool has(uint16_t index, uint8_t sub = 0) const { return objects_.count(key(index, sub)) != 0; }
    // The object's value as an integer ($NODEID resolved); ConfigError naming the file, its
    // line and what it is `for` when the object or its value is missing or not a number.
    int64_t integer(uint16_t index, uint8_t sub, const char* for_what) const;
    const std::vector<Tpdo>& tpdos() const { return tpdos_; } // the valid ones, by number

private:
    static uint32_t key(uint16_t index, uint8_t sub) { return uint32_t(index) << 8 | sub; }
    void read(const std::string& text);
    void read_tpdos();
    std::string where(uint16_t index, uint8_t sub) const;

    std::string path_;
    int node_id_ = 0;
    std::map<uint32_t, OdObject> objects_;
    std::vector<Tpdo> tpdos_;
};

} // namespace dexmon::adapter
