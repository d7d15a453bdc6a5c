// What decode() needs, precomputed when a DBC is read: each signal's bytes, shift and mask, how
// its physical value is rounded, the order of decoding, each multiplexer's known values. Bit
// numbering is cantools': @1 counts from the LSB of byte 0 upwards; @0 names the MSB in the
// same numbering and runs on MSB-first through the bytes (Motorola "forward").
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "dbc_source.hpp"

namespace dexmon::adapter::detail {

namespace {

// Whole numbers small enough that raw (|raw| < 2^64) * f + o stays inside 128 bits.
bool small_whole(double v) { return v == std::trunc(v) && std::fabs(v) < 0x1p62; }

void plan_bits(DbcSignal& s)
{
    DbcSignalPlan& p = s.plan;
    const unsigned len = s.length_bits;
    if (s.byte_order == ByteOrder::kLittleEndian) {
        p.first_byte = uint8_t(s.start_bit / 8);
        p.bytes = uint8_t((s.start_bit + len - 1) / 8 - p.first_byte + 1);
        p.shift = uint8_t(s.start_bit % 8);
    } else {
        const unsigned msb = 8 * (s.start_bit / 8) + 7 - s.start_bit % 8; // in the MSB-first stream
        p.first_byte = uint8_t(msb / 8);
        p.bytes = uint8_t((msb + len - 1) / 8 - p.first_byte + 1);
        p.shift = uint8_t(8 * p.bytes - (msb - 8 * p.first_byte) - len);
    }
    p.mask = len >= 64 ? ~uint64_t(0) : (uint64_t(1) << len) - 1;
}

// Every value of a multiplexer that selects a signal or has a VAL_ name, merged and sorted.
std::vector<DbcMuxRange> known_values(const DbcMessage& m, int mux)
{
    std::vector<DbcMuxRange> r;
    for (const DbcSignal& s : m.signals)
        if (s.multiplexer == mux) r.insert(r.end(), s.multiplexer_values.begin(), s.multiplexer_values.end());
    for (const DbcValueName& n : m.signals[size_t(mux)].value_names) r.push_back(DbcMuxRange{n.value, n.value});
    std::sort(r.begin(), r.end(), [](const DbcMuxRange& a, const DbcMuxRange& b) { return a.lo < b.lo; });
    std::vector<DbcMuxRange> merged;
    for (const DbcMuxRange& x : r) {
        if (!merged.empty() && x.lo <= merged.back().hi + 1 && merged.back().hi != INT64_MAX)
            merged.back().hi = std::max(merged.back().hi, x.hi);
        else
            merged.push_back(x);
    }
    return merged;
}

int depth(const DbcMessage& m, int i)
{
    int d = 0;
    for (int k = m.signals[size_t(i)].multiplexer; k >= 0; k = m.signals[size_t(k)].multiplexer) ++d;
    return d;
}

} // namespace

// cantools' conversions (BaseConversion.factory): factor 1 and offset 0 give the raw value;
// whole factor and offset, on an integer signal, Python integers (exact); otherwise Python
// computes raw * factor as an integer when the factor is written as one, then adds the
// offset in floating point.
void choose_scaling(DbcSignal& s, const std::string& factor_text)
{
    DbcSignalPlan& p = s.plan;
    const bool is_float = s.type == ValueType::kFloat32 || s.type == ValueType::kFloat64;
    if (s.factor == 1 && s.offset == 0) {
        p.scaling = Scaling::kIdentity;
    } else if (is_float) {
        p.scaling = Scaling::kDouble;
    } else if (small_whole(s.factor) && small_whole(s.offset)) {
        p.scaling = Scaling::kExactInt;
    } else if (is_integer_text(factor_text) && small_whole(s.factor)) {
        p.scaling = Scaling::kExactProduct;
    } else {
        p.scaling = Scaling::kDouble;
    }
    p.factor_int = small_whole(s.factor) ? int64_t(s.factor) : 0;
    p.offset_int = small_whole(s.offset) ? int64_t(s.offset) : 0;
}

void plan_message(DbcMessage& m)
{
    for (DbcSignal& s : m.signals) plan_bits(s);
    for (size_t i = 0; i < m.signals.size(); ++i)
        if (m.signals[i].is_multiplexer) m.signals[i].known_values = known_values(m, int(i));
    std::vector<std::pair<int, uint16_t>> order;
    for (size_t i = 0; i < m.signals.size(); ++i) order.emplace_back(depth(m, int(i)), uint16_t(i));
    std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    m.decode_order.clear();
    for (const auto& o : order) m.decode_order.push_back(o.second);
}

} // namespace dexmon::adapter::detail
