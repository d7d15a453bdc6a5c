// The arm's joint count, the one constant every layer sizes its per-joint arrays by (the
// protocol's DXM_NUM_JOINTS and the alarm inputs are tied to it by static_assert).
#pragma once
#include <array>

namespace dexmon {

constexpr int kJoints = 6;
using Arr6 = std::array<double, kJoints>; // one value per joint, joint 1 first

} // namespace dexmon
