#include <Eigen/Core>
#include <cmath>
#include <string_view>

#include "fuzz_entries.hpp"
#include "hvt/core/error.hpp"
#include "hvt/identification/model.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::fuzz {

int FuzzModelJson(const uint8_t* data, std::size_t size) {
  using namespace identification;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Model m;
  try {
    m = ParseModelText(text, "fuzz.json");
  } catch (const core::InputError&) {
    return 1;
  }
  HVT_DEMAND(m.num_states() > 0, "model without states accepted");
  HVT_DEMAND(m.initial_state >= 0 && m.initial_state < m.num_states(), "initial state");
  for (const auto& st : m.states) {
    HVT_DEMAND(st.theta.size() == static_cast<Eigen::Index>(m.regressors.size()), "theta size");
    HVT_DEMAND(st.theta.allFinite() && std::isfinite(st.sigma2), "non-finite state accepted");
    for (const auto& c : st.switch_to) {
      HVT_DEMAND(c.to_state >= 0 && c.to_state < m.num_states(), "switch target out of range");
    }
  }
  // What skillid writes must read back.
  const Model back = FromJson(ToJson(m), "fuzz.json (round trip)");
  HVT_DEMAND(back.num_states() == m.num_states() && back.regressors == m.regressors &&
                 back.segments.size() == m.segments.size(),
             "model changed in a save/load round trip");
  // Run it forward as the haptic loop would (Configure may refuse regressors it cannot feed).
  TrainerModelRunner runner;
  try {
    runner.Configure(m);
  } catch (const core::InputError&) {
    return 0;
  }
  runner.Reset(m.initial_position);
  for (int k = 0; k < 200; ++k) {
    const double v = 0.05 * std::sin(0.01 * k);
    (void)runner.Step(1e-3, v, 0.0);
    HVT_DEMAND(runner.state() >= 0 && runner.state() < m.num_states(), "runner state");
  }
  return 0;
}

}  // namespace hvt::fuzz
