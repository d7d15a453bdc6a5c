// The daemon core's real model: doc/MODEL.md's Evaluator behind the ModelPort, swapped on SIGHUP.
// Included by the programs that build a core on the model (dexmond, dexmon calibrate), not by the core.
#pragma once
#include <memory>

#include "dexmon/daemon/ports.hpp"

namespace dexmon::daemon {

// The real model: doc/MODEL.md's Evaluator; reset() swaps in a new one (SIGHUP).
class EvaluatorModel final : public ModelPort {
public:
    EvaluatorModel(const ArmModel& model, const Config& cfg) : e_(std::make_unique<Evaluator>(model, cfg)) {}
    void reset(const ArmModel& model, const Config& cfg) { e_ = std::make_unique<Evaluator>(model, cfg); }
    void evaluate(const EvalInput& in, EvalResult& out) noexcept override { e_->evaluate(in, out); }
    void evaluate_viscosity(const EvalInput& in, EvalResult& out) noexcept override { e_->evaluate_viscosity(in, out); }

private:
    std::unique_ptr<Evaluator> e_;
};

} // namespace dexmon::daemon
