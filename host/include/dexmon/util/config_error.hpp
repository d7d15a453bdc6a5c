// The one error type of every configuration, URDF, DBC or command-line input: what() names
// the file, the field path (and the line where it is known) and what is wrong.
#pragma once
#include <stdexcept>

namespace dexmon {

// Example: "deepsea_arm.yaml:23: actuators.efficiency[2] (joint 3): 1.3 is above 1".
class ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

} // namespace dexmon
