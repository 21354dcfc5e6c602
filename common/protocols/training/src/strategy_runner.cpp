// StrategyRunner: every strategy built at start-up, bumpless switching by cross-fading.
#include <algorithm>
#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::training {
namespace {

/// Cross-fade weight of the new strategy: smoothstep, 0 → 1 with zero slope at both ends.
double Smoothstep(double s) noexcept {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace

StrategyRunner::StrategyRunner(const std::string& initial, const StrategyParams& params)
    : params_(params), previous_params_(params) {
  for (const StrategyInfo& row : Strategies()) all_.push_back(row.make(row));
  active_ = StrategyRow(initial).wire_code;  // throws, listing the accepted names
}

int StrategyRunner::IndexOf(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < all_.size(); ++i) {
    if (name == all_[i]->Name()) return static_cast<int>(i);
  }
  return -1;
}

const char* StrategyRunner::active_name() const noexcept { return all_[active_]->Name(); }

const Strategy* StrategyRunner::strategy(int index) const noexcept {
  if (index < 0 || index >= static_cast<int>(all_.size())) return nullptr;
  return all_[static_cast<std::size_t>(index)].get();
}

bool StrategyRunner::Select(int index, const StrategyParams& params) noexcept {
  if (index < 0 || index >= static_cast<int>(all_.size())) return false;
  if (index == active_) {
    params_ = params;
    return true;
  }
  // A switch during a blend: the new pair starts from what the hand feels now (carry).
  carry_pending_ = blending() && have_last_;
  previous_ = active_;
  previous_params_ = params_;
  prev_origin_from_switch_ = origin_from_switch_;
  prev_origin_self_ = origin_self_;
  prev_origin_peer_ = origin_peer_;
  origin_pending_ = true;  // the new strategy's origins: the positions at its first tick
  active_ = index;
  params_ = params;
  all_[static_cast<std::size_t>(active_)]->Reset();
  blend_total_s_ = std::max(0.0, params.blend_ms) * 1e-3;
  blend_left_s_ = blend_total_s_;
  if (blend_total_s_ <= 0.0) {
    previous_ = -1;
    carry_pending_ = false;
  }
  return true;
}

void StrategyRunner::Reset() noexcept {
  for (auto& s : all_) s->Reset();
  previous_ = -1;
  blend_left_s_ = blend_total_s_ = 0.0;
  carry_pending_ = have_last_ = false;
  origin_pending_ = origin_from_switch_ = prev_origin_from_switch_ = false;
  carry_f_.setZero();
  carry_v_.setZero();
}

void StrategyRunner::Apply(const StrategyInput& in_trial, scenes::SceneOutput& out,
                           StrategyEffects& fx) noexcept {
  if (origin_pending_ && in_trial.scene) {
    origin_pending_ = false;
    origin_from_switch_ = true;
    origin_self_ = in_trial.scene->self.p_W;
    origin_peer_ = in_trial.scene->peer.p_W;
  }
  in_active_ = in_trial;
  if (origin_from_switch_) {
    in_active_.self_origin_W = origin_self_;
    in_active_.peer_origin_W = origin_peer_;
  }
  const StrategyInput& in = in_active_;
  if (!blending() || previous_ < 0) {
    all_[static_cast<std::size_t>(active_)]->Apply(params_, in, out, fx);
    last_f_ = out.f_d_W;
    last_v_ = out.v_d_W;
    have_last_ = true;
    return;
  }
  // Both run on the scene's output; the new one's effects are reported.
  scratch_ = out;
  scratch_fx_ = fx;
  in_previous_ = in_trial;
  if (prev_origin_from_switch_) {
    in_previous_.self_origin_W = prev_origin_self_;
    in_previous_.peer_origin_W = prev_origin_peer_;
  }
  all_[static_cast<std::size_t>(previous_)]->Apply(previous_params_, in_previous_, scratch_,
                                                   scratch_fx_);
  all_[static_cast<std::size_t>(active_)]->Apply(params_, in, out, fx);
  if (scratch_.causality != out.causality && in.scene) {
    // The old output in the new causality, from what the device measures now: an admittance
    // display holds the hand with the reaction −f_meas; an impedance display moves at v.
    if (out.causality == scenes::Causality::kImpedance) {
      scratch_.f_d_W = -in.scene->self.f_meas_W;
    } else {
      scratch_.v_d_W = in.scene->self.v_W;
    }
  }
  const double dt = in.scene ? in.scene->dt_s : 1e-3;
  blend_left_s_ = std::max(0.0, blend_left_s_ - dt);
  const double w = Smoothstep(1.0 - blend_left_s_ / blend_total_s_);
  Eigen::Vector3d f = w * out.f_d_W + (1.0 - w) * scratch_.f_d_W;
  Eigen::Vector3d v = w * out.v_d_W + (1.0 - w) * scratch_.v_d_W;
  if (carry_pending_) {
    // Evaluate the pair at weight 0 (the old strategy's output) against the last output.
    carry_f_ = last_f_ - scratch_.f_d_W;
    carry_v_ = last_v_ - scratch_.v_d_W;
    carry_pending_ = false;
  }
  f += (1.0 - w) * carry_f_;
  v += (1.0 - w) * carry_v_;
  out.f_d_W = f;
  out.v_d_W = v;
  out.f_peer_W = w * out.f_peer_W + (1.0 - w) * scratch_.f_peer_W;
  last_f_ = f;
  last_v_ = v;
  have_last_ = true;
  if (blend_left_s_ <= 0.0) {
    previous_ = -1;
    carry_f_.setZero();
    carry_v_.setZero();
  }
}

}  // namespace hvt::training
