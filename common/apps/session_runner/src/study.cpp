#include "hvt/session_runner/study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>
#include <thread>

#include "hvt/collision/generated_meshes.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/device/simulated_people.hpp"
#include "hvt/evaluation/distance.hpp"
#include "hvt/evaluation/features.hpp"
#include "hvt/haptic_node/haptic_node_app.hpp"
#include "hvt/identification/model.hpp"
#include "hvt/plot/svg_plot.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/session/start_gate.hpp"
#include "hvt/session_runner/virtual_pair.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/training/trainer_model_device.hpp"
#include "hvt/vr/vr_server_app.hpp"

namespace hvt::session_runner {
// The protocols (hvt::session) this runner drives.
using session::Phase;
using session::PhaseName;
using session::Protocol;
using session::ProtocolConfig;
using session::ProtocolKind;
using session::StartGate;
using session::StartGateConfig;
using session::TrialPlan;
namespace {

constexpr int64_t kTickNs = 1'000'000;  // 1 kHz

const std::vector<GroupSpec>& Groups() {
  // Every group follows the study protocol (one stopping rule). The intact groups are the rows
  // of the strategy table (training::Strategies(): study_group is the group's canonical and
  // only accepted spelling, "fvl-model" for the strategy "fvl_model"; model_trainer). An
  // ablation is its strategy with the parameter that removes the channel the strategy works
  // through.
  static const std::vector<GroupSpec> g = [] {
    std::vector<GroupSpec> v;
    for (const training::StrategyInfo& row : training::Strategies()) {
      v.push_back({row.study_group, ProtocolKind::kStudy, row.name, row.model_trainer, {}, ""});
    }
    // Ablations: HVO without its spoken cues, FD without the displayed force, FVL with γ = 0.
    v.push_back({"hvo-nocue", ProtocolKind::kStudy, "hvo", false, {{"hvo_cues", 0.0}}, "hvo"});
    v.push_back({"fd-noforce", ProtocolKind::kStudy, "fd1", false, {{"fd_force_gain", 0.0}}, "fd"});
    v.push_back({"fvl-gamma0",
                 ProtocolKind::kStudy,
                 "fvl",
                 false,
                 {{"gamma_per_s", 0.0}, {"gamma_f_N_per_m", 0.0}},
                 "fvl"});
    return v;
  }();
  return g;
}

std::atomic<int> g_domain{2000};

/// One node's record of the current trial, and the trial's marks from its events.
struct Collected {
  std::vector<evaluation::Sample> samples;
  evaluation::TrialMarks marks;
  bool ended = false;                            ///< end point, overshoot or time limit
  std::vector<std::pair<double, double>> curve;  ///< (t, thrust) every 10 ms
  std::vector<uint32_t> cues;  ///< cues the node's strategy sent to the peer, not yet delivered
  uint32_t cues_sent = 0;      ///< cues this node's strategy sent in the trial
  double start_wait_s = 0.0;   ///< simulated time the trial waited for the start state [s]
};

void Drain(haptics::HapticLoop& loop, uint32_t trial, Collected& c) {
  haptics::TickRecord r;
  while (loop.record().TryPop(r)) {
    if (r.trial != trial || !r.trial_running) continue;
    evaluation::Sample s;
    s.t_s = r.t_trial_s;
    s.thrust_N = r.f_meas[2];  // the drill axis: +z (scenes::TraitsOf("drilling"))
    s.feed_velocity_mps = r.v[2];
    s.depth_m = r.progress;
    s.scene_state = r.scene_state;
    c.samples.push_back(s);
    if (r.sequence % 10 == 0) c.curve.emplace_back(s.t_s, s.thrust_N);
  }
  haptics::LoopEvent e;
  while (loop.events().TryPop(e)) {
    if (e.kind == haptics::LoopEventKind::kCueSent) {
      c.cues.push_back(static_cast<uint32_t>(e.detail));  // the Cue message of a live session
      ++c.cues_sent;
      continue;
    }
    if (e.kind != haptics::LoopEventKind::kSceneEvent || e.trial != trial) continue;
    switch (e.detail) {
      case scenes::kEventCollision:
        if (!c.marks.sim_start_s) c.marks.sim_start_s = e.t_s;
        break;
      case scenes::kEventDrillStart:
        if (!c.marks.drill_start_s) c.marks.drill_start_s = e.t_s;
        break;
      case scenes::kEventEndPoint:
        if (!c.marks.sim_stop_s) c.marks.sim_stop_s = e.t_s;
        c.ended = true;
        break;
      case scenes::kEventOvershoot:
        c.marks.overshoot = true;
        c.ended = true;
        break;
      case scenes::kEventTimeLimit:
        c.marks.closed_s = e.t_s;
        c.ended = true;
        break;
      default:
        break;
    }
  }
}

/// A trainer and a student haptic_node (the product's app objects) and a VrServer on the
/// in-process transport, ticked by hand on a virtual clock.
class VirtualPair {
 public:
  VirtualPair(const GroupSpec& g, int index, const StudyConfig& c) {
    part_ = InProcessParticipant(g_domain.fetch_add(1));
    server_ = std::make_unique<vr::VrServer>(vr::VrServerConfig{}, *part_, DrillingWorld());
    PairSpec spec;
    spec.seed = c.seed;
    spec.index = index;
    spec.learner = c.learner;
    // Only the enhancement group sees the force indicator and hears the cues; every other
    // group gets the between-trial feedback alone and what its strategy gives (thesis Ch. 5).
    if (g.strategy != "enhanced") spec.scene_config = c.out_dir + "/scene_plain.json";
    spec.model_trainer = g.model_trainer;
    spec.trainer_model = c.trainer_model;
    spec.trainer_reference = c.trainer_reference;
    spec.accept_non_passive = c.accept_non_passive;
    const auto [s, t] = PairConfigs(spec);
    cli::TransportOptions net;
    student_ = std::make_unique<haptic_node::HapticNodeApp>(s, net, part_.get(), nullptr);
    trainer_ = std::make_unique<haptic_node::HapticNodeApp>(t, net, part_.get(), nullptr);
    t_ = core::MonotonicNs();
    for (const auto& [name, value] : g.params) {
      core::TrainingCommandMsg m = MakeCommand(core::CommandKind::kSetParameter, 0, "");
      core::SetText(m.parameter, name);
      m.value = value;
      Command(m);
    }
    Tick(300);  // both present, contacts flowing
    Discard();
  }
  ~VirtualPair() {
    student_.reset();
    trainer_.reset();
    server_.reset();
  }
  void Tick(int n) {
    for (int i = 0; i < n; ++i) {
      t_ += kTickNs;
      trainer_->loop().Tick(t_);
      student_->loop().Tick(t_);
    }
  }
  void Command(const core::TrainingCommandMsg& m) {
    trainer_->control().Apply(m);
    student_->control().Apply(m);
  }
  /// What EventReporter and TrainingControl do over DDS in a live session: a cue sent by one
  /// node's strategy is heard by the other.
  static void Deliver(Collected& from, haptic_node::HapticNodeApp& to) {
    for (uint32_t code : from.cues) {
      core::CueMsg q;
      core::SetText(q.target_user, to.config().user);
      q.kind = core::CueKind::kVerbal;
      q.code = code;
      to.control().ApplyCue(q);
    }
    from.cues.clear();
  }
  void Discard() {
    Collected junk;
    Drain(student_->loop(), ~0u, junk);
    Drain(trainer_->loop(), ~0u, junk);
  }
  /// The study's trial start (README "Sessions"): ticks the virtual clock until both users'
  /// tools are out of contact and at rest (StartGate fed from the loops' records), at most
  /// `timeout_s` of simulated time; then throws naming the user and why. Returns the
  /// simulated time waited [s].
  double WaitForStart(uint32_t n, double timeout_s) {
    StartGateConfig gc;
    gc.timeout_s = timeout_s;
    StartGate gate_s(gc), gate_t(gc);
    const int64_t t0 = t_;
    for (;;) {
      Tick(10);
      Observe(student_->loop(), gate_s);
      Observe(trainer_->loop(), gate_t);
      if (gate_s.ready() && gate_t.ready()) return static_cast<double>(t_ - t0) * 1e-9;
      if (static_cast<double>(t_ - t0) * 1e-9 >= timeout_s) {
        const bool s_late = !gate_s.ready();
        throw std::runtime_error(
            "trial " + std::to_string(n) + " cannot start: " + (s_late ? "student" : "trainer") +
            "'s tool is not out of contact and at rest after " + core::FormatNumber(timeout_s) +
            " s (" + (s_late ? gate_s : gate_t).Why() + ")");
      }
    }
  }
  static void Observe(haptics::HapticLoop& loop, StartGate& gate) {
    haptics::TickRecord r;
    while (loop.record().TryPop(r)) {
      const double v = std::sqrt(r.v[0] * r.v[0] + r.v[1] * r.v[1] + r.v[2] * r.v[2]);
      gate.Observe(static_cast<double>(r.t_ns) * 1e-9, r.scene_state, v);
    }
    haptics::LoopEvent e;
    while (loop.events().TryPop(e)) {
    }
  }
  /// Runs trial n with `strategy` from the start state (WaitForStart) to its end (or the
  /// limit), then `settle_s` with the trial stopped (the people withdraw).
  void Trial(uint32_t n, const std::string& strategy, double limit_s, double settle_s,
             double start_timeout_s, Collected& student, Collected& trainer) {
    student.start_wait_s = WaitForStart(n, start_timeout_s);
    Command(MakeCommand(core::CommandKind::kSetStrategy, n, strategy));
    Command(MakeCommand(core::CommandKind::kStartTrial, n, strategy));
    const int max_ticks = static_cast<int>((limit_s + 1.0) * 1000);
    for (int k = 0; k < max_ticks && !student.ended; k += 10) {
      Tick(10);
      Drain(student_->loop(), n, student);
      Drain(trainer_->loop(), n, trainer);
      Deliver(trainer, *student_);
      Deliver(student, *trainer_);
    }
    Command(MakeCommand(core::CommandKind::kStopTrial, n, strategy));
    Tick(2);
    Drain(student_->loop(), n, student);
    Drain(trainer_->loop(), n, trainer);
    Tick(static_cast<int>(settle_s * 1000));
    Discard();
  }

 private:
  std::unique_ptr<transport::Participant> part_;
  std::unique_ptr<vr::VrServer> server_;
  std::unique_ptr<haptic_node::HapticNodeApp> student_, trainer_;
  int64_t t_ = 0;
};

evaluation::EvaluationConfig EvalConfig(const StudyConfig&) {
  return evaluation::EvaluationConfig{};
}

/// The trainer's evaluation vector p_t: the simulated skilled trainer's own first trial.
evaluation::FeatureVector ReferenceTrainer(const StudyConfig& c) {
  GroupSpec g{"reference", ProtocolKind::kStudy, "control", false, {}, ""};
  VirtualPair pair(g, 0, c);
  Collected s, t;
  pair.Trial(1, "control", 60.0, 0.5, c.start_timeout_s, s, t);
  const auto m = evaluation::EvaluateTrial(t.samples, t.marks, EvalConfig(c));
  return evaluation::ToVector(m.features);
}

std::string Fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

struct TrialStats {
  double median = std::nan(""), q25 = std::nan(""), q75 = std::nan("");
  int n = 0;
};

struct GroupStats {
  std::string name, ablation_of;
  int students = 0, reached = 0;
  std::vector<double> ttc;  ///< per student; never reached = max_trials + 1 (censored)
  double ttc_median = 0, ttc_ci_low = 0, ttc_ci_high = 0;
  std::vector<TrialStats> L, D_ts;  ///< per trial index
  double L_first = 0, L_last = 0, D_first = 0, D_last = 0;
  /// Students whose L sequence differs from the control student of the same index (another
  /// length, or ≥ 1 %-point in a trial); -1: not applicable.
  int differs_from_control = -1;
};

/// Linear-interpolation quantile (type 7) of a non-empty sample.
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double h = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

TrialStats Describe(const std::vector<double>& all) {
  std::vector<double> v;
  for (double x : all) {
    if (std::isfinite(x)) v.push_back(x);
  }
  TrialStats t;
  t.n = static_cast<int>(v.size());
  if (v.empty()) return t;
  t.median = Quantile(v, 0.5);
  t.q25 = Quantile(v, 0.25);
  t.q75 = Quantile(v, 0.75);
  return t;
}

/// Kaplan–Meier median of the trials to criterion: `t` per student, `event` false for a
/// student censored (never reached the criterion within max_trials). max_trials + 1 when the
/// survival never falls to one half (the median is not reached).
double KaplanMeierMedian(const std::vector<double>& t, const std::vector<bool>& event,
                         int max_trials) {
  std::vector<std::size_t> order(t.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return t[a] < t[b]; });
  double surv = 1.0;
  std::size_t i = 0;
  while (i < order.size()) {
    const double ti = t[order[i]];
    std::size_t at_risk = order.size() - i, d = 0, j = i;
    for (; j < order.size() && t[order[j]] == ti; ++j) d += event[order[j]] ? 1 : 0;
    if (d > 0) {
      surv *= 1.0 - static_cast<double>(d) / static_cast<double>(at_risk);
      if (surv <= 0.5 + 1e-12) return ti;
    }
    i = j;
  }
  return max_trials + 1.0;
}

std::string TtcText(double v, int max_trials) {
  if (!std::isfinite(v)) return "";
  if (v > max_trials) return "> " + std::to_string(max_trials);
  return Fmt(v, 1);
}

struct Checks {
  double min_T_simstart_s = HUGE_VAL, min_duration_s = HUGE_VAL, max_start_wait_s = 0.0;
  int trials = 0;
};

Checks CheckTrials(const std::vector<StudentResult>& results) {
  Checks k;
  for (const auto& r : results) {
    for (std::size_t i = 0; i < r.L.size(); ++i) {
      ++k.trials;
      k.max_start_wait_s = std::max(k.max_start_wait_s, r.start_wait_s[i]);
      if (i == 0) continue;
      // A trial without any contact has no T_simstart: it counts as the whole trial.
      const double ts = std::isfinite(r.T_simstart[i]) ? r.T_simstart[i] : r.duration_s[i];
      k.min_T_simstart_s = std::min(k.min_T_simstart_s, ts);
      k.min_duration_s = std::min(k.min_duration_s, r.duration_s[i]);
    }
  }
  return k;
}

std::vector<GroupStats> Summarise(const std::vector<GroupSpec>& groups,
                                  const std::vector<StudentResult>& results, const StudyConfig& c) {
  std::vector<GroupStats> out;
  std::map<int, const StudentResult*> control;
  bool has_control = false;
  for (const auto& r : results) {
    if (r.group == "control") {
      control[r.student] = &r;
      has_control = true;
    }
  }
  for (const auto& g : groups) {
    GroupStats s;
    s.name = g.name;
    s.ablation_of = g.ablation_of;
    std::vector<const StudentResult*> rs;
    for (const auto& r : results) {
      if (r.group == g.name) rs.push_back(&r);
    }
    s.students = static_cast<int>(rs.size());
    std::vector<bool> event;
    std::vector<double> first_L, last_L, first_d, last_d;
    std::size_t longest = 0;
    for (const auto* r : rs) {
      const bool reached = r->trials_to_criterion > 0;
      s.reached += reached ? 1 : 0;
      s.ttc.push_back(reached ? r->trials_to_criterion : c.max_trials + 1.0);
      event.push_back(reached);
      first_L.push_back(r->L.front());
      last_L.push_back(r->L.back());
      first_d.push_back(r->D_ts.front());
      last_d.push_back(r->D_ts.back());
      longest = std::max(longest, r->L.size());
    }
    s.ttc_median = KaplanMeierMedian(s.ttc, event, c.max_trials);
    // Bootstrap over students (fixed seed: the same intervals for the same results).
    std::mt19937_64 rng(c.seed * 0x9E3779B97F4A7C15ull + 17);
    std::uniform_int_distribution<std::size_t> pick(0, rs.size() - 1);
    std::vector<double> boot;
    constexpr int kBoot = 2000;
    std::vector<double> bt(rs.size());
    std::vector<bool> be(rs.size());
    for (int b = 0; b < kBoot; ++b) {
      for (std::size_t i = 0; i < rs.size(); ++i) {
        const std::size_t k = pick(rng);
        bt[i] = s.ttc[k];
        be[i] = event[k];
      }
      boot.push_back(KaplanMeierMedian(bt, be, c.max_trials));
    }
    std::sort(boot.begin(), boot.end());
    s.ttc_ci_low = boot[static_cast<std::size_t>(0.025 * kBoot)];
    s.ttc_ci_high = boot[static_cast<std::size_t>(0.975 * kBoot) - 1];
    for (std::size_t n = 0; n < longest; ++n) {
      std::vector<double> l, d;
      for (const auto* r : rs) {
        if (n < r->L.size()) {
          l.push_back(r->L[n]);
          d.push_back(r->D_ts[n]);
        }
      }
      s.L.push_back(Describe(l));
      s.D_ts.push_back(Describe(d));
    }
    s.L_first = Quantile(first_L, 0.5);
    s.L_last = Quantile(last_L, 0.5);
    s.D_first = Quantile(first_d, 0.5);
    s.D_last = Quantile(last_d, 0.5);
    if (has_control && g.name != "control") {
      s.differs_from_control = 0;
      for (const auto* r : rs) {
        const auto it = control.find(r->student);
        if (it == control.end()) continue;
        // Differs: another number of trials, or L apart by ≥ 1 %-point in a common trial
        // (a trainer who holds still instead of drilling shifts timings by a tick or two).
        const auto& a = r->L;
        const auto& b = it->second->L;
        bool differs = a.size() != b.size();
        for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
          differs = differs || std::abs(a[i] - b[i]) >= 1.0;
        }
        s.differs_from_control += differs ? 1 : 0;
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

const std::vector<GroupSpec>& StudyGroups() { return Groups(); }

GroupSpec ParseGroup(const std::string& name) {
  for (const auto& g : Groups()) {
    if (g.name == name) return g;
  }
  std::string list;
  for (const auto& g : Groups()) list += (list.empty() ? "" : ", ") + g.name;
  throw core::InputError("unknown group '" + name + "'; accepted: " + list);
}

StudentResult RunStudent(const GroupSpec& g, int index, const StudyConfig& c,
                         const std::array<double, 7>& p_t) {
  const auto t0 = std::chrono::steady_clock::now();
  StudentResult r;
  r.group = g.name;
  r.student = index;
  ProtocolConfig pc;
  pc.kind = g.protocol;
  pc.strategy = g.strategy;
  pc.max_trials = c.max_trials;
  Protocol protocol(pc);
  VirtualPair pair(g, index, c);
  const evaluation::EvaluationConfig ec = EvalConfig(c);
  for (TrialPlan plan = protocol.Next(); !plan.done; plan = protocol.Next()) {
    Collected s, t;
    pair.Trial(static_cast<uint32_t>(plan.trial), plan.strategy, pc.trial_limit_s, c.settle_s,
               c.start_timeout_s, s, t);
    const auto m = evaluation::EvaluateTrial(s.samples, s.marks, ec);
    const double d = evaluation::WeightedDistance(p_t, evaluation::ToVector(m.features),
                                                  evaluation::kTable52Weights);
    protocol.Record(m.skill_level_percent);
    r.L.push_back(m.skill_level_percent);
    r.D_ts.push_back(d);
    r.phases.push_back(plan.phase);
    r.strategies.push_back(plan.strategy);
    r.T_simstart.push_back(s.marks.sim_start_s ? *s.marks.sim_start_s : std::nan(""));
    r.duration_s.push_back(s.samples.empty() ? 0.0 : s.samples.back().t_s);
    r.start_wait_s.push_back(s.start_wait_s);
    r.cues.push_back(t.cues_sent);
    if (r.first_curve.empty()) r.first_curve = s.curve;
    r.last_curve = s.curve;
  }
  r.trials = static_cast<int>(r.L.size());
  const TrialPlan end = protocol.Next();
  if (end.reason.find("maximum") == std::string::npos) r.trials_to_criterion = r.trials;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace {

/// Checks every input of the study before anything is created (a refusal changes nothing on
/// disk), fills in the shipped trainer model, creates the output folder and writes the plain
/// scene's config. Returns the checked configuration; `groups` gets the parsed groups.
StudyConfig PrepareStudy(const StudyConfig& config, std::vector<GroupSpec>& groups) {
  StudyConfig c = config;
  if (c.students < 1 || c.students > 1000) throw core::InputError("--students must be 1 to 1000");
  if (c.threads < 1 || c.threads > 64) throw core::InputError("--threads must be 1 to 64");
  device::ParseLearner(c.learner);  // InputError listing two-rate, emken
  for (const auto& n : c.groups) groups.push_back(ParseGroup(n));
  if (c.trainer_model.empty()) {
    c.trainer_model = std::string(HVT_MODELS_DIR) + "/drilling_trainer.json";
    if (c.trainer_reference.empty()) {
      c.trainer_reference = std::string(HVT_MODELS_DIR) + "/drilling_trainer_reference.csv";
    }
  }
  if (c.out_dir.empty()) throw core::InputError("--out DIR is required");
  identification::LoadModel(c.trainer_model);  // InputError naming the file
  if (!c.trainer_reference.empty()) training::LoadReference(c.trainer_reference);
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path out(c.out_dir);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
      throw core::InputError("--out: '" + c.out_dir + "' exists and is not a folder");
    }
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec)) {
      throw core::InputError("--out: the folder '" + parent.string() + "' that would hold '" +
                             c.out_dir + "' does not exist (only the last folder is created)");
    }
    if (!fs::exists(out, ec) && !fs::create_directory(out, ec)) {
      throw core::InputError("--out: cannot create '" + c.out_dir + "': " + ec.message());
    }
  }
  {
    std::ofstream probe(c.out_dir + "/results.csv");
    if (!probe) throw core::InputError("--out: cannot write into '" + c.out_dir + "'");
  }

  {
    nlohmann::json plain = scenes::DefaultSceneConfig("drilling");
    plain["visual_force_indicator"] = false;
    plain["motion_indicators"] = false;
    plain["end_position_warning"] = false;
    plain["acoustic_cue"] = false;
    std::ofstream(c.out_dir + "/scene_plain.json") << plain.dump(2) << "\n";
  }
  return c;
}

struct StudyJob {
  GroupSpec g;
  int index;
};

/// Runs every student of every group on `c.threads` workers; the first student that throws
/// ends the study (rethrown here). `total_s` gets the wall time.
std::vector<StudentResult> RunPopulation(const std::vector<StudyJob>& jobs, const StudyConfig& c,
                                         const std::array<double, 7>& p_t, std::ostream& progress,
                                         double& total_s) {
  std::vector<StudentResult> results(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex out_mu;
  std::size_t done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::exception_ptr failure;  // the first student that threw (under out_mu)
  auto worker = [&] {
    for (std::size_t j; (j = next.fetch_add(1)) < jobs.size();) {
      try {
        results[j] = RunStudent(jobs[j].g, jobs[j].index, c, p_t);
      } catch (...) {
        // Never std::terminate from a worker: the first error ends the study with one line.
        std::lock_guard<std::mutex> lock(out_mu);
        if (!failure) failure = std::current_exception();
        next.store(jobs.size());
        return;
      }
      std::lock_guard<std::mutex> lock(out_mu);
      ++done;
      const auto& r = results[j];
      progress << "study: [" << done << "/" << jobs.size() << "] " << r.group << " student "
               << r.student << ": " << r.trials << " trials, last L = " << Fmt(r.L.back(), 1)
               << " %, " << (r.trials_to_criterion > 0 ? "criterion reached" : "never skillful")
               << " (" << Fmt(r.wall_s, 1) << " s)" << std::endl;
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < std::min<int>(c.threads, static_cast<int>(jobs.size())); ++k) {
    pool.emplace_back(worker);
  }
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return results;
}

/// results.csv: one row per trial.
void WriteResultsCsv(const StudyConfig& c, const std::vector<StudentResult>& results) {
  std::ofstream f(c.out_dir + "/results.csv");
  f << "group,student,trial,phase,strategy,L_percent,D_ts,T_simstart_s,duration_s,"
       "start_wait_s,cues\n";
  for (const auto& r : results) {
    for (std::size_t i = 0; i < r.L.size(); ++i) {
      f << r.group << "," << r.student << "," << i + 1 << "," << PhaseName(r.phases[i]) << ","
        << r.strategies[i] << "," << Fmt(r.L[i], 2) << "," << Fmt(r.D_ts[i], 4) << ","
        << Fmt(r.T_simstart[i], 3) << "," << Fmt(r.duration_s[i], 3) << ","
        << Fmt(r.start_wait_s[i], 3) << "," << r.cues[i] << "\n";
    }
  }
}

/// The groups' statistics with their index by name and the ranking of the intact groups.
struct StudyTables {
  std::vector<GroupStats> stats;
  std::map<std::string, const GroupStats*> by_name;
  std::vector<std::pair<double, std::string>> ranking;
};

/// summary.csv and summary.md.
void WriteSummary(const StudyConfig& c, const StudyTables& t, const Checks& checks,
                  std::size_t students, double total_s) {
  const auto& stats = t.stats;
  const auto& by_name = t.by_name;
  const auto& ranking = t.ranking;
  std::ofstream csv(c.out_dir + "/summary.csv");
  std::ofstream md(c.out_dir + "/summary.md");
  csv << "group,students,reached_criterion,median_trials_to_criterion,ci95_low,ci95_high,"
         "median_L_first,median_L_last,median_D_ts_first,median_D_ts_last,"
         "differs_from_control\n";
  md << "Learner: " << c.learner << "; " << c.students << " students per group, seed " << c.seed
     << ", at most " << c.max_trials << " trials (never reached: censored at " << c.max_trials
     << ").\n\n"
     << "| group | students | reached | trials to criterion: KM median [95 % CI] | L trial 1 "
        "→ 6 → 11 [%] (median) | D_ts trial 1 → 11 (median) | L differs from control |\n"
        "|---|---|---|---|---|---|---|\n";
  auto at = [](const std::vector<TrialStats>& v, int n) {
    return n <= static_cast<int>(v.size()) ? v[static_cast<std::size_t>(n - 1)].median
                                           : std::nan("");
  };
  for (const auto& g : stats) {
    csv << g.name << "," << g.students << "," << g.reached << "," << Fmt(g.ttc_median, 1) << ","
        << Fmt(g.ttc_ci_low, 1) << "," << Fmt(g.ttc_ci_high, 1) << "," << Fmt(g.L_first, 1) << ","
        << Fmt(g.L_last, 1) << "," << Fmt(g.D_first, 3) << "," << Fmt(g.D_last, 3) << ","
        << g.differs_from_control << "\n";
    md << "| " << g.name << " | " << g.students << " | " << g.reached << " | "
       << TtcText(g.ttc_median, c.max_trials) << " [" << TtcText(g.ttc_ci_low, c.max_trials) << ", "
       << TtcText(g.ttc_ci_high, c.max_trials) << "] | " << Fmt(at(g.L, 1), 1) << " → "
       << Fmt(at(g.L, 6), 1) << " → " << Fmt(at(g.L, 11), 1) << " | " << Fmt(at(g.D_ts, 1), 3)
       << " → " << Fmt(at(g.D_ts, 11), 3) << " | "
       << (g.differs_from_control < 0
               ? std::string("–")
               : std::to_string(g.differs_from_control) + " of " + std::to_string(g.students))
       << " |\n";
  }
  md << "\nRanking by the median trials to criterion (fewer is better): ";
  for (std::size_t i = 0; i < ranking.size(); ++i) {
    md << (i ? " < " : "") << ranking[i].second << " (" << TtcText(ranking[i].first, c.max_trials)
       << ")";
  }
  md << "\n\nAblations (ablated − intact median trials to criterion):";
  for (const auto& g : stats) {
    if (g.ablation_of.empty() || !by_name.count(g.ablation_of)) continue;
    md << " " << g.name << " − " << g.ablation_of << " = "
       << Fmt(g.ttc_median - by_name.at(g.ablation_of)->ttc_median, 1) << ";";
  }
  md << "\n\nPer trial (median [IQR] over the students still in their session):\n\n"
        "| group | trial | n | L [%] | D_ts |\n|---|---|---|---|---|\n";
  for (const auto& g : stats) {
    for (std::size_t i = 0; i < g.L.size(); ++i) {
      md << "| " << g.name << " | " << i + 1 << " | " << g.L[i].n << " | " << Fmt(g.L[i].median, 1)
         << " [" << Fmt(g.L[i].q25, 1) << ", " << Fmt(g.L[i].q75, 1) << "] | "
         << Fmt(g.D_ts[i].median, 3) << " [" << Fmt(g.D_ts[i].q25, 3) << ", "
         << Fmt(g.D_ts[i].q75, 3) << "] |\n";
    }
  }
  md << "\nTrials 2 and later: T_simstart ≥ " << Fmt(checks.min_T_simstart_s, 2)
     << " s (minimum), shortest trial " << Fmt(checks.min_duration_s, 2) << " s, longest wait for "
     << "the start state " << Fmt(checks.max_start_wait_s, 2) << " s.\n\n"
     << students << " students in " << Fmt(total_s, 1) << " s ("
     << Fmt(total_s / static_cast<double>(students), 2) << " s per student, " << c.threads
     << " threads).\n";
}

/// The pictures (SVG): D_ts per trial, trials to criterion, first vs last thrust.
void WritePictures(const StudyConfig& c, const std::vector<GroupSpec>& groups,
                   const std::vector<StudentResult>& results, const StudyTables& t) {
  const auto& by_name = t.by_name;
  {
    plot::Plot p;
    p.title = "D_ts per trial (mean over the students of each group; Fig. 5.13–5.14)";
    p.x_label = "trial";
    p.y_label = "D_ts (eq. 5.10)";
    for (const auto& g : groups) {
      plot::Series s;
      s.name = g.name;
      for (int t = 0; t < c.max_trials; ++t) {
        double sum = 0;
        int n = 0;
        for (const auto& r : results) {
          if (r.group == g.name && t < r.trials && std::isfinite(r.D_ts[t])) {
            sum += r.D_ts[t];
            ++n;
          }
        }
        if (n > 0) {
          s.x.push_back(t + 1);
          s.y.push_back(sum / n);
        }
      }
      p.series.push_back(s);
    }
    std::ofstream(c.out_dir + "/dts_per_trial.svg") << plot::RenderSvg(p);
  }
  {
    plot::Plot p;
    p.title = "Trials to criterion per student, sorted (Fig. 5.12); never = max + 1";
    p.x_label = "student (sorted)";
    p.y_label = "trials";
    for (const auto& g : groups) {
      plot::Series s;
      s.name = g.name;
      s.bars = true;
      std::vector<double> v = by_name.at(g.name)->ttc;
      std::sort(v.begin(), v.end());
      for (std::size_t i = 0; i < v.size(); ++i) {
        s.x.push_back(static_cast<double>(i + 1));
        s.y.push_back(v[i]);
      }
      p.series.push_back(s);
    }
    std::ofstream(c.out_dir + "/trials_to_criterion.svg") << plot::RenderSvg(p);
  }
  for (const auto& g : groups) {
    for (const auto& r : results) {
      if (r.group != g.name || r.student != 0) continue;
      plot::Plot p;
      p.title = "Thrust of student 0 of " + g.name + ", first vs last trial (Fig. 5.15–5.17)";
      p.x_label = "trial time [s]";
      p.y_label = "thrust [N]";
      plot::Series a{"trial 1", {}, {}, false},
          b{"trial " + std::to_string(r.trials), {}, {}, false};
      for (const auto& [x, y] : r.first_curve) {
        a.x.push_back(x);
        a.y.push_back(y);
      }
      for (const auto& [x, y] : r.last_curve) {
        b.x.push_back(x);
        b.y.push_back(y);
      }
      p.series = {a, b};
      p.h_lines = {{37.0, "f_min 37 N"}, {44.0, "f_max 44 N"}};
      std::ofstream(c.out_dir + "/force_" + g.name + ".svg") << plot::RenderSvg(p);
    }
  }
}

/// study.json: the bench keys of the study (README "Measured figures"), nested objects.
void WriteStudyJson(const StudyConfig& c, const StudyTables& t, const Checks& checks,
                    std::size_t students, double total_s) {
  const auto& stats = t.stats;
  const auto& by_name = t.by_name;
  const auto& ranking = t.ranking;
  nlohmann::json j;
  j["study"] = {{"seconds_per_student", total_s / static_cast<double>(students)},
                {"students", students},
                {"students_per_group", c.students},
                {"wall_s", total_s},
                {"threads", c.threads},
                {"seed", c.seed},
                {"learner", c.learner},
                {"max_trials", c.max_trials}};
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  for (const auto& [m, name] : ranking) j["study"]["median_trials_to_criterion"][name] = m;
  for (const auto& g : stats) {
    nlohmann::json& o = j["study"][g.name];
    o["trials_to_criterion"] = {
        {"median", num(g.ttc_median)},     {"ci95_low", num(g.ttc_ci_low)},
        {"ci95_high", num(g.ttc_ci_high)}, {"reached", g.reached},
        {"students", g.students},          {"censored_at", c.max_trials + 1}};
    for (std::size_t i = 0; i < g.L.size(); ++i) {
      const std::string n = std::to_string(i + 1);
      o["L_at_trial"][n] = {{"median", num(g.L[i].median)},
                            {"q25", num(g.L[i].q25)},
                            {"q75", num(g.L[i].q75)},
                            {"n", g.L[i].n}};
      o["D_ts_at_trial"][n] = {{"median", num(g.D_ts[i].median)},
                               {"q25", num(g.D_ts[i].q25)},
                               {"q75", num(g.D_ts[i].q75)},
                               {"n", g.D_ts[i].n}};
    }
    if (g.differs_from_control >= 0) o["differs_from_control"] = g.differs_from_control;
    if (!g.ablation_of.empty() && by_name.count(g.ablation_of)) {
      const GroupStats& intact = *by_name.at(g.ablation_of);
      j["study"]["ablation"][g.ablation_of] = {
          {"group", g.name},
          {"delta_trials", num(g.ttc_median - intact.ttc_median)},
          {"ablated_median", num(g.ttc_median)},
          {"intact_median", num(intact.ttc_median)}};
    }
  }
  j["study"]["checks"] = {{"min_T_simstart_s_trial2plus", num(checks.min_T_simstart_s)},
                          {"min_duration_s_trial2plus", num(checks.min_duration_s)},
                          {"max_start_wait_s", num(checks.max_start_wait_s)},
                          {"trials", checks.trials}};
  std::ofstream(c.out_dir + "/study.json") << j.dump(2) << "\n";
}

}  // namespace

std::vector<StudentResult> RunStudy(const StudyConfig& config, std::ostream& progress) {
  std::vector<GroupSpec> groups;
  const StudyConfig c = PrepareStudy(config, groups);
  progress << "study: reference trial of the skilled trainer (p_t of eq. 5.10)" << std::endl;
  const auto p_t = ReferenceTrainer(c);

  std::vector<StudyJob> jobs;
  for (const auto& g : groups) {
    for (int i = 0; i < c.students; ++i) jobs.push_back({g, i});
  }
  double total_s = 0;
  const std::vector<StudentResult> results = RunPopulation(jobs, c, p_t, progress, total_s);
  const Checks checks = CheckTrials(results);
  WriteResultsCsv(c, results);
  // Statistics per group (README "The in-silico study"): L and D_ts at every trial index over
  // the students still in their session, trials to criterion with "never" censored at the
  // maximum (Kaplan–Meier median), bootstrap 95 % intervals over the students.
  StudyTables t;
  t.stats = Summarise(groups, results, c);
  for (const auto& g : t.stats) t.by_name[g.name] = &g;
  for (const auto& g : t.stats) {
    if (g.ablation_of.empty()) t.ranking.emplace_back(g.ttc_median, g.name);
  }
  std::stable_sort(t.ranking.begin(), t.ranking.end());
  WriteSummary(c, t, checks, jobs.size(), total_s);
  WritePictures(c, groups, results, t);
  WriteStudyJson(c, t, checks, jobs.size(), total_s);
  progress << "study: " << jobs.size() << " students in " << Fmt(total_s, 1) << " s; " << c.out_dir
           << "/summary.md" << std::endl;
  return results;
}

}  // namespace hvt::session_runner
