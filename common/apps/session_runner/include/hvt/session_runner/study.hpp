#pragma once
/// The in-silico study (thesis Ch. 5 with simulated people): for every group a population of
/// simulated students runs the group's protocol in one process on a virtual clock — the very
/// haptic loops, scenes, strategies, simulated displays, trainer model, collision server
/// (VrServer on the in-process transport) and metrics of the live product; only the clock and
/// the transport differ. A 54-trial student takes seconds.
///
///   session study --groups control,hvo,fd,fvl,hvo-model,fd-model,fvl-model --students 8
///                 --seed 1 --out DIR

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hvt/session/protocol.hpp"

namespace hvt::session_runner {

/// One group of the study: its protocol, the strategy of its training trials, its trainer.
struct GroupSpec {
  std::string name;                ///< as given (e.g. "fvl-model")
  session::ProtocolKind protocol;  ///< multi-user groups, trainer-model groups, control
  std::string strategy;            ///< training::StrategyNames() entry
  bool model_trainer;              ///< the identified trainer model drives the trainer's display
  /// Strategy parameters set on both nodes before the first trial (the ablations).
  std::vector<std::pair<std::string, double>> params;
  /// An ablation: the intact group it is compared with ("" for an intact group).
  std::string ablation_of;
};
/// Every group: one per strategy (training::StrategyInfo::study_group, e.g. "fd" for fd1,
/// "fvl-model" for fvl_model), then the ablations hvo-nocue, fd-noforce, fvl-gamma0.
[[nodiscard]] const std::vector<GroupSpec>& StudyGroups();
/// The StudyGroups() entry of `name`. Throws core::InputError listing them for another name.
[[nodiscard]] GroupSpec ParseGroup(const std::string& name);

struct StudyConfig {
  std::vector<std::string> groups = {"control", "hvo", "fd", "fvl"};
  int students = 8;
  uint64_t seed = 1;
  std::string out_dir;
  int threads = 2;
  std::string trainer_model;       ///< model JSON for the *-model groups ("" = the shipped one)
  std::string trainer_reference;   ///< its reference velocity CSV ("" = the shipped one)
  bool accept_non_passive = true;  ///< the shipped drilling model has non-passive states
  int max_trials = 54;
  double settle_s = 0.5;  ///< simulated time after a trial's stop before the start gate [s]
  /// A trial starts once both tools are out of contact and at rest; after this much
  /// simulated time the study stops with an error naming the user [s].
  double start_timeout_s = 30.0;
  std::string learner = "two-rate";  ///< the students' learning model: two-rate | emken
};

struct StudentResult {
  std::string group;
  int student = 0;
  std::vector<double> L, D_ts;
  std::vector<session::Phase> phases;
  std::vector<std::string> strategies;  ///< per trial: the strategy it ran ("control" = alone)
  int trials = 0;
  int trials_to_criterion = -1;      ///< the trial that completed the criterion (-1: never)
  std::vector<double> T_simstart;    ///< per trial: the student's first contact [s] (NaN: none)
  std::vector<double> duration_s;    ///< per trial: its length (last sample) [s]
  std::vector<double> start_wait_s;  ///< per trial: simulated wait for the start state [s]
  std::vector<uint32_t> cues;        ///< per trial: cues the trainer's strategy sent
  double wall_s = 0.0;
  /// Thrust over trial time of the first and the last trial (Fig. 5.15–5.17).
  std::vector<std::pair<double, double>> first_curve, last_curve;
};

/// Runs one student of one group (virtual clock). `p_t` is the trainer's evaluation vector
/// (5.13) the distances are measured to.
[[nodiscard]] StudentResult RunStudent(const GroupSpec& group, int index, const StudyConfig& c,
                                       const std::array<double, 7>& p_t);

/// The whole study: writes DIR/results.csv, DIR/summary.csv, DIR/summary.md and the pictures
/// (SVG), prints progress on `progress`. Returns the results.
std::vector<StudentResult> RunStudy(const StudyConfig& c, std::ostream& progress);

}  // namespace hvt::session_runner
