#include "hvt/training/reference_models.hpp"

#include <string>
#include <vector>

namespace hvt::training {
namespace {

using identification::Model;

struct Row {
  std::vector<double> theta;  // in the model's regressor order
  double from_x;              // threshold to enter this state (rising), ignored for state 0
};

Model Chain(std::vector<std::string> regressors, const std::vector<Row>& rows, double x0,
            const char* note) {
  Model m;
  m.method = "wkm";
  m.regressors = std::move(regressors);
  m.has_position = true;
  m.initial_state = 0;
  m.initial_position = x0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    identification::StateModel s;
    s.theta = Eigen::Map<const Eigen::VectorXd>(rows[i].theta.data(),
                                                static_cast<Eigen::Index>(rows[i].theta.size()));
    s.note = note;
    if (i + 1 < rows.size()) {
      identification::SwitchCondition c;
      c.to_state = static_cast<int>(i + 1);
      c.threshold = rows[i + 1].from_x;
      c.rising = true;
      c.count = 1;
      s.switch_to.push_back(c);
    }
    identification::JudgeStability(m.regressors, &s);
    m.states.push_back(s);
  }
  return m;
}

}  // namespace

Model PushButtonTrainerModel() {
  return Chain(
      {"xd", "x", "1"},
      {{{22.0, -32.0, 0.0}, 0.0}, {{61.0, 498.0, -20.0}, 0.037}, {{121.0, 1012.0, -55.0}, 0.070}},
      0.0, "thesis Table 3.6 (push-button, WKM)");
}

Model DrillingTrainerModel() {
  return Chain({"xdd", "xd", "x", "1"},
               {{{1.9, -259.9, 449.1, -33.5}, 0.0},
                {{17.8, 3528.3, 154.5, -13.1}, 0.124},
                {{1.2, 251.5, 31.3, 32.3}, 0.153},
                {{0.5, 108.1, 72.1, 26.1}, 0.162}},
               0.10, "thesis Table 3.4 (BD-MTS, WKM)");
}

}  // namespace hvt::training
