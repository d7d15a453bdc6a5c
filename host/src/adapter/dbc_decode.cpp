// DBC frame decoding with no allocation: each signal's bytes, shift, mask and scaling come
// precomputed (dbc_plan.cpp); multiplexers are decoded before the signals they select.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "dbc_source.hpp"

namespace dexmon::adapter {

namespace {

uint64_t extract(const DbcSignal& s, const uint8_t* data) noexcept
{
    const DbcSignalPlan& p = s.plan;
    const uint8_t* b = data + p.first_byte;
    unsigned __int128 acc = 0;
    if (s.byte_order == ByteOrder::kBigEndian)
        for (unsigned k = 0; k < p.bytes; ++k) acc = acc << 8 | b[k];
    else
        for (unsigned k = 0; k < p.bytes; ++k) acc |= (unsigned __int128)b[k] << (8 * k);
    uint64_t bits = uint64_t(acc >> p.shift) & p.mask;
    if (s.type == ValueType::kSigned && s.length_bits < 64 && (bits >> (s.length_bits - 1) & 1)) bits |= ~p.mask;
    return bits;
}

double physical(const DbcSignal& s, uint64_t raw) noexcept
{
    const DbcSignalPlan& p = s.plan;
    if (s.type == ValueType::kFloat32 || s.type == ValueType::kFloat64) {
        double x;
        if (s.type == ValueType::kFloat32) {
            float f;
            const uint32_t b = uint32_t(raw);
            std::memcpy(&f, &b, sizeof f);
            x = f;
        } else {
            std::memcpy(&x, &raw, sizeof x);
        }
        return p.scaling == Scaling::kIdentity ? x : x * s.factor + s.offset;
    }
    const __int128 x = s.type == ValueType::kSigned ? __int128(int64_t(raw)) : __int128(raw);
    switch (p.scaling) {
    case Scaling::kIdentity: return double(x);
    case Scaling::kExactInt: return double(x * p.factor_int + p.offset_int);
    case Scaling::kExactProduct: return double(x * p.factor_int) + s.offset;
    case Scaling::kDouble: break;
    }
    const double d = s.type == ValueType::kSigned ? double(int64_t(raw)) : double(raw);
    return d * s.factor + s.offset;
}

bool in_ranges(const std::vector<DbcMuxRange>& r, __int128 v) noexcept
{
    for (const DbcMuxRange& x : r)
        if (v >= x.lo && v <= x.hi) return true;
    return false;
}

} // namespace

DecodeStatus decode(const DbcMessage& m, const uint8_t* data, size_t len, DbcValue* out) noexcept
{
    if (len < m.length_bytes) {
        for (size_t i = 0; i < m.signals.size(); ++i) out[i] = DbcValue{};
        return DecodeStatus::kShortFrame;
    }
    DecodeStatus status = DecodeStatus::kOk;
    for (const uint16_t i : m.decode_order) {
        const DbcSignal& s = m.signals[i];
        DbcValue& v = out[i];
        v.raw = extract(s, data);
        v.physical = physical(s, v.raw);
        v.present = true;
        if (s.multiplexer >= 0) {
            const DbcValue& mux = out[s.multiplexer];
            v.present =
                mux.present && in_ranges(s.multiplexer_values, raw_integer(m.signals[size_t(s.multiplexer)], mux));
        }
        if (v.present && s.is_multiplexer && !in_ranges(s.known_values, raw_integer(s, v)))
            status = DecodeStatus::kUnknownMultiplexerValue;
    }
    return status;
}

const std::string* value_name(const DbcSignal& s, const DbcValue& v) noexcept
{
    if (s.type == ValueType::kFloat32 || s.type == ValueType::kFloat64) return nullptr;
    const __int128 x = raw_integer(s, v);
    if (x > INT64_MAX) return nullptr;
    const auto it = std::lower_bound(s.value_names.begin(), s.value_names.end(), int64_t(x),
                                     [](const DbcValueName& n, int64_t value) { return n.value < value; });
    return it != s.value_names.end() && it->value == int64_t(x) ? &it->name : nullptr;
}

} // namespace dexmon::adapter
