#include "skillid_app.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "hvt/cli/cli.hpp"
#include "hvt/core/error.hpp"
#include "hvt/identification/identify.hpp"
#include "hvt/identification/record.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::skillid {
namespace {

using core::InputError;
namespace id = identification;

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

int ParseStates(const std::string& s) {
  if (s == "auto") return 0;
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || v < 1) {
    throw InputError("--states: '" + s + "' is not a positive number or 'auto'");
  }
  return v;
}

// Where a trial comes from: a plain CSV (--input, columns named by the flags) or a haptic_node
// record as it is (--record: the axis, force and time are picked and converted).
struct TrialSource {
  std::string input, record;
  id::RecordOptions options;
};

void AddTrialOptions(CLI::App* cmd, TrialSource& s, const std::string& input_flag,
                     const std::string& input_help) {
  cmd->add_option(input_flag, s.input, input_help);
  cmd->add_option("--record", s.record,
                  "a haptic_node trial record as it is (haptic_node --record FILE): position, "
                  "velocity and force of --axis, time in s from the trial start; instead of " +
                      input_flag);
  cmd->add_option("--trial", s.options.trial,
                  "with --record: the rows while trial N ran (0 = the first trial that ran; a "
                  "record without a session's trials is read whole)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--until", s.options.until,
                  "with --record: task_end = the rows up to the end of the task (the record's "
                  "events: end point, overshoot or time limit; what follows is the hand holding "
                  "or withdrawing until the trial stopped); stop = every row of the trial")
      ->check(CLI::IsMember({"task_end", "stop"}))
      ->capture_default_str();
  cmd->add_option("--axis", s.options.axis,
                  "with --record: task axis x, y or z; auto = the record's task_axis column if "
                  "it has one, else z (drilling, buttons, wall)")
      ->check(CLI::IsMember({"auto", "x", "y", "z"}))
      ->capture_default_str();
  cmd->add_option("--force", s.options.force,
                  "with --record: measured = force sensor f<axis> (admittance scenes such as "
                  "drilling: this one); rendered = the scene's force fd<axis> (impedance scenes: "
                  "wall, buttons, box, saw)")
      ->check(CLI::IsMember({"measured", "rendered"}))
      ->capture_default_str();
  cmd->add_option("--time", s.options.time,
                  "with --record: clock = t_ns; ticks = tick number x the median period (a "
                  "simulated display integrates with the tick, not the jittering clock)")
      ->check(CLI::IsMember({"clock", "ticks"}))
      ->capture_default_str();
}

// Loads the trial. For a record the table has the columns t, x, xd, f and `*columns_fixed` is
// set (the column flags do not apply). Throws core::InputError.
id::CsvTable LoadTrial(const TrialSource& s, const std::string& time_column, const char* input_flag,
                       bool* columns_fixed, std::ostream& out) {
  *columns_fixed = false;
  if (s.input.empty() == s.record.empty()) {
    throw InputError(std::string("give either ") + input_flag +
                     " FILE (CSV with a header row) or --record FILE (haptic_node record)");
  }
  if (!s.record.empty()) {
    const id::RecordTrial tr = id::TrialFromRecord(id::ReadCsvFile(s.record), s.options);
    *columns_fixed = true;
    out << "skillid: record " << s.record << ": axis " << tr.axis << " (position "
        << tr.position_column << ", velocity " << tr.velocity_column << ", force "
        << tr.force_column << "), time from " << tr.time_column << " in s from the trial start\n";
    if (tr.rows_after_task_end > 0) {
      out << "skillid: record " << s.record << ": up to the end of the task (row "
          << tr.task_end_row << " of the trial); the " << tr.rows_after_task_end
          << " rows after it left out (--until stop keeps them)\n";
    }
    return tr.table;
  }
  id::CsvTable table = id::ReadCsvFile(s.input);
  if (id::LooksLikeRecord(table) && table.Find(time_column) < 0) {
    throw InputError(s.input +
                     ": a haptic_node record (columns t_ns, seq, x, y, z, ...): read it with "
                     "--record " +
                     s.input + " [--axis x|y|z] [--force measured|rendered]");
  }
  return table;
}

// Progress on stderr: one line rewritten in place, only once a run has taken over a second.
class Progress {
 public:
  Progress(std::ostream& err, bool quiet) : err_(err), quiet_(quiet) {}
  ~Progress() {
    if (shown_) err_ << '\n';
  }
  id::ProgressFn Fn() {
    if (quiet_) return {};
    return [this](const std::string& stage, int done, int total) {
      const auto now = std::chrono::steady_clock::now();
      if (now - start_ < std::chrono::seconds(1) || now - last_ < std::chrono::milliseconds(200)) {
        if (done != total || !shown_) return;
      }
      last_ = now;
      shown_ = true;
      err_ << "\rskillid: " << stage << ' ' << done << '/' << total << "   " << std::flush;
    };
  }

 private:
  std::ostream& err_;
  bool quiet_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

struct IdentifyArgs {
  TrialSource trial;
  std::string out, output_column = "f", regressors = "xdd,xd,x,1", method = "wkm";
  std::string states = "3", topology = "left-right", neighborhood = "knn", switching = "viterbi";
  std::string time_column = "t", position_column = "x";
  int neighbors = -1, window = 0, restarts = -1, iterations = 100, derivative_window = 20;
  int max_states = 6, min_segment = 0;
  uint64_t seed = 1;
  double epsilon = 3.0, epsilon_err = 3.5;
  bool no_refine = false, quiet = false;
};

void RunIdentify(const IdentifyArgs& a, std::ostream& out, std::ostream& err) {
  id::IdentifyConfig c;
  c.method = a.method;
  c.states = ParseStates(a.states);
  c.regression.output_column = a.output_column;
  c.regression.regressors = SplitComma(a.regressors);
  c.regression.time_column = a.time_column;
  c.regression.position_column = a.position_column;
  c.regression.derivative.half_window = a.derivative_window;
  c.kmeans.seed = c.wkm.seed = c.ssimp.seed = a.seed;
  c.kmeans.intensity_window = c.wkm.intensity_window = c.ssimp.intensity_window = a.window;
  if (a.restarts > 0) c.kmeans.restarts = c.wkm.restarts = c.ssimp.restarts = a.restarts;
  c.wkm.neighbors = a.neighbors > 0 ? a.neighbors : 0;  // 0: chosen from the data
  c.wkm.neighborhood =
      a.neighborhood == "time" ? id::Neighborhood::kTimeWindow : id::Neighborhood::kRegressorSpace;
  c.wkm.refine_boundaries = !a.no_refine;
  c.wkm.min_segment = c.kmeans.min_segment = a.min_segment;
  c.ssimp.topology = a.topology == "ergodic" ? id::Topology::kErgodic : id::Topology::kLeftRight;
  c.ssimp.switching =
      a.switching == "min-error" ? id::Switching::kMinimumError : id::Switching::kViterbi;
  c.ssimp.max_iterations = a.iterations;
  c.ssimp.epsilon = a.epsilon;
  c.ssimp.stop_on_model_error = a.switching == "min-error";
  c.selection.max_states = a.max_states;
  c.selection.epsilon_err = a.epsilon_err;

  bool fixed = false;
  const id::CsvTable table = LoadTrial(a.trial, a.time_column, "--input", &fixed, out);
  if (fixed) {
    c.regression.output_column = "f";
    c.regression.time_column = "t";
    c.regression.position_column = "x";
  }
  const id::Regression reg = id::BuildRegression(table, c.regression);
  Progress progress(err, a.quiet);
  const id::Model m = id::Identify(reg, c, progress.Fn());
  id::SaveModel(m, a.out);
  out << "skillid: " << m.method << ", " << m.num_states()
      << " states, mean |e| = " << m.mean_abs_error << " N (3.22), log-likelihood " << m.loglik
      << " -> " << a.out << '\n';
  for (const auto& note : m.switching_notes) out << "skillid: switching: " << note << '\n';
  if (m.details.is_object() && m.details.value("ridged_local_datasets", 0) > 0) {
    out << "skillid: " << m.details["ridged_local_datasets"].get<int>() << " of " << reg.rows()
        << " local datasets were near-singular (the hand held still within them) and were "
           "fitted with a ridge term\n";
  }
}

void RunSimulate(const std::string& model_path, const TrialSource& source,
                 const std::string& out_path, const std::string& time_column,
                 const std::string& velocity_column, const std::string& position_column,
                 std::ostream& out) {
  const id::Model m = id::LoadModel(model_path);
  bool fixed = false;
  const id::CsvTable table = LoadTrial(source, time_column, "--velocity", &fixed, out);
  const id::SimulationInput in =
      fixed ? id::SimulationInputFromCsv(table, m, "t", "xd", "x")
            : id::SimulationInputFromCsv(table, m, time_column, velocity_column, position_column);
  const id::SimulationResult r = id::Simulate(m, in);
  id::CsvTable res;
  res.header = {"t", "x", "xd", "xdd", "f", "state"};
  res.columns.assign(6, {});
  for (Eigen::Index k = 0; k < in.t.size(); ++k) {
    res.columns[0].push_back(in.t[k]);
    res.columns[1].push_back(r.position[k]);
    res.columns[2].push_back(r.velocity[k]);
    res.columns[3].push_back(r.acceleration[k]);
    res.columns[4].push_back(r.force[k]);
    res.columns[5].push_back(r.state[static_cast<std::size_t>(k)]);
  }
  id::WriteCsvFile(out_path, res);
  out << "skillid: simulated " << in.t.size() << " samples -> " << out_path << '\n';
}

void RunReport(const std::string& model_path, const TrialSource& source,
               const std::string& time_column, const std::string& position_column,
               std::ostream& out) {
  const id::Model m = id::LoadModel(model_path);
  bool fixed = false;
  const id::CsvTable table = LoadTrial(source, time_column, "--input", &fixed, out);
  const std::string input_path = fixed ? source.record : source.input;
  id::RegressionConfig rc;
  rc.output_column = fixed ? "f" : m.output;
  rc.regressors = m.regressors;
  rc.time_column = fixed ? "t" : time_column;
  rc.position_column = fixed ? "x" : position_column;
  rc.derivative = m.derivative;
  const id::Regression reg = id::BuildRegression(table, rc);

  out << "model " << model_path << ": method " << m.method << ", " << m.num_states()
      << " states, output " << m.output << ", mean |e| on its trial " << m.mean_abs_error
      << " N, log-likelihood " << m.loglik << "\n\n";
  std::ostringstream head;
  head << std::left << std::setw(6) << "state" << std::setw(10) << "samples";
  for (const auto& r : m.regressors) head << std::setw(13) << ("theta[" + r + "]");
  head << std::setw(11) << "sigma2" << std::setw(8) << "stable" << std::setw(9) << "passive"
       << "switch";
  out << head.str() << '\n';
  for (int i = 0; i < m.num_states(); ++i) {
    const auto& st = m.states[static_cast<std::size_t>(i)];
    std::ostringstream row;
    row << std::left << std::setw(6) << i << std::setw(10) << st.n_samples;
    for (Eigen::Index c = 0; c < st.theta.size(); ++c) {
      std::ostringstream v;
      v << std::setprecision(5) << st.theta[c];
      row << std::setw(13) << v.str();
    }
    std::ostringstream s2;
    s2 << std::setprecision(4) << st.sigma2;
    row << std::setw(11) << s2.str() << std::setw(8) << (st.stable ? "yes" : "no") << std::setw(9)
        << (st.passive ? "yes" : "no");
    for (const auto& c : st.switch_to) {
      row << "-> " << c.to_state;
      if (c.variable == "position" || c.variable == "velocity") {
        const bool pos = c.variable == "position";
        row << (pos ? " at x " : " at xd ") << (c.rising ? ">= " : "<= ") << std::setprecision(4)
            << c.threshold + (c.rising ? c.hysteresis : -c.hysteresis) << (pos ? " m" : " m/s");
      } else if (c.variable == "time") {
        row << " after " << std::setprecision(4) << c.threshold << " s in the state";
      }
      row << " (v " << std::setprecision(3) << c.velocity << " m/s, f " << c.force << " N) ";
    }
    out << row.str() << '\n';
  }
  if (m.transition.size() > 0) {
    out << "\ntransition matrix:\n";
    for (Eigen::Index i = 0; i < m.transition.rows(); ++i) {
      out << "  ";
      for (Eigen::Index j = 0; j < m.transition.cols(); ++j) {
        out << std::setw(12) << std::setprecision(5) << m.transition(i, j);
      }
      out << '\n';
    }
  }
  // Model error on the given trial: (a) the model run forward along the trial's measured
  // trajectory (its own switching), (b) the best state per sample (3.53).
  const Eigen::Index n = reg.rows();
  double best_sum = 0.0, best_max = 0.0;
  Eigen::VectorXd row(reg.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    row = reg.X.row(k).transpose();
    double b = 1e300;
    for (int i = 0; i < m.num_states(); ++i)
      b = std::min(b, std::abs(reg.y[k] - m.Predict(i, row.data())));
    best_sum += b;
    best_max = std::max(best_max, b);
  }
  out << "\nmodel error on " << input_path << " (" << n << " samples):\n";
  if (reg.velocity.size() == n && reg.t.size() == n) {
    // Twice: along the recorded position (the switching sees where the trainer really was),
    // and integrating the velocity from the first position as the haptic node does — the
    // second is the figure that counts (a model that only replays on the recorded position
    // drifts off its thresholds when it runs as the trainer).
    id::SimulationInput in = id::SimulationInputFromRegression(reg, m);
    auto report = [&](const char* what, const id::Model& model, const id::SimulationInput& input) {
      const Eigen::ArrayXd e = (id::Simulate(model, input).force - reg.y).array();
      out << "  run forward " << what << ": mean |e| = " << e.abs().mean()
          << " N, rms = " << std::sqrt(e.square().mean()) << " N, max |e| = " << e.abs().maxCoeff()
          << " N";
      if (m.mean_abs_error > 0.0) {
        out << ", " << e.abs().mean() / m.mean_abs_error << "x the identification's";
      }
      out << '\n';
    };
    report("on the recorded position", m, in);
    in.position.resize(0);
    id::Model integrated = m;
    if (reg.position.size() == n) integrated.initial_position = reg.position[0];
    report("integrating the velocity (as the node does; this one counts)", integrated, in);
  } else {
    out << "  run forward: not possible (the file has no time/velocity)\n";
  }
  out << "  best state per sample (3.53): mean |e| = " << best_sum / static_cast<double>(n)
      << " N, max = " << best_max << " N\n";
}

}  // namespace

int RunSkillid(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "skillid: hybrid identification of trainer skill as switching impedances "
      "f = m*xdd + d*xd + k*x + f0 (Esen 2007, Ch. 3).\n"
      "Input CSV: a header row, one sample per row, t in seconds; xd/xdd missing from the file "
      "are derived from x and t by a local quadratic fit (low-pass differentiator); '1' is the "
      "constant. A haptic_node record is read as it is with --record FILE [--axis x|y|z] "
      "[--force measured|rendered] (columns: common/loop/haptics/README.md).\n"
      "Exit codes: 0 ok, 2 usage or input error (one line on stderr), 1 internal error.",
      "skillid"};
  app.require_subcommand(1);

  IdentifyArgs ia;
  CLI::App* identify = app.add_subcommand("identify", "identify a trainer model from a trial");
  AddTrialOptions(identify, ia.trial, "--input", "trial CSV (header row, e.g. t,x,f; t in s)");
  identify->add_option("--output-column", ia.output_column, "measured force column (--input)")
      ->capture_default_str();
  identify
      ->add_option("--regressors", ia.regressors,
                   "comma list of regressors: xdd, xd, x, 1 or CSV column names (max 4)")
      ->capture_default_str();
  identify
      ->add_option("--method", ia.method,
                   "kmeans (baseline), wkm (weighted K-means in "
                   "parameter space), ssimp (HMM)")
      ->check(CLI::IsMember({"kmeans", "wkm", "ssimp"}))
      ->capture_default_str();
  identify
      ->add_option("--states", ia.states,
                   "number of states N, or auto (error + intensity "
                   "analysis over 1..--max-states)")
      ->capture_default_str();
  identify
      ->add_option(
          "--neighbors", ia.neighbors,
          "WKM local dataset size c (default: from the data, max(10, n/14), doubled while the "
          "local datasets are singular)")
      ->check(CLI::PositiveNumber);
  identify
      ->add_option("--neighborhood", ia.neighborhood,
                   "WKM local datasets: knn (nearest in regressor space) or time (window)")
      ->check(CLI::IsMember({"knn", "time"}))
      ->capture_default_str();
  identify
      ->add_option("--window", ia.window,
                   "intensity analysis window h in samples (0: auto n/140, 1: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  identify
      ->add_option("--restarts", ia.restarts,
                   "random restarts (default kmeans 20, wkm 50, ssimp 10)")
      ->check(CLI::PositiveNumber);
  identify->add_option("--seed", ia.seed, "random seed (results are deterministic)")
      ->check(cli::NonNegativeInteger())
      ->capture_default_str();
  identify->add_option("--topology", ia.topology, "SS-Imp topology")
      ->check(CLI::IsMember({"left-right", "ergodic"}))
      ->capture_default_str();
  identify
      ->add_option("--switching", ia.switching,
                   "SS-Imp switching: viterbi, or min-error (3.53-3.55, stops at --epsilon)")
      ->check(CLI::IsMember({"viterbi", "min-error"}))
      ->capture_default_str();
  identify->add_option("--iterations", ia.iterations, "SS-Imp Baum-Welch iterations (max)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  identify->add_option("--epsilon", ia.epsilon, "SS-Imp min-error threshold [N]")
      ->capture_default_str();
  identify->add_option("--max-states", ia.max_states, "largest s tried by --states auto")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  identify->add_option("--epsilon-err", ia.epsilon_err, "error threshold of (3.23) [N]")
      ->capture_default_str();
  identify
      ->add_option("--time-column", ia.time_column,
                   "time column [s] (--input; a column in ns is refused: use --record)")
      ->capture_default_str();
  identify->add_option("--position-column", ia.position_column, "position column [m] (--input)")
      ->capture_default_str();
  identify
      ->add_option("--derivative-window", ia.derivative_window,
                   "half window w of the differentiator [samples]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  identify->add_flag("--no-refine", ia.no_refine,
                     "WKM: plain thesis Step 3 (no boundary refinement)");
  identify
      ->add_option("--min-segment", ia.min_segment,
                   "boundary refinement dissolves a state's visit shorter than this [samples] "
                   "into its neighbour (0 = from the data: the samples in 2.5 ms, at least 2)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  identify->add_flag("--quiet", ia.quiet, "no progress line on stderr");
  identify->add_option("--out", ia.out, "model JSON to write")->required();

  std::string model, sim_out, time_col = "t", vel_col = "xd", pos_col = "x";
  TrialSource sim_src, rep_src;
  CLI::App* simulate =
      app.add_subcommand("simulate", "run a model forward along a velocity profile");
  simulate->add_option("--model", model, "model JSON")->required();
  AddTrialOptions(simulate, sim_src, "--velocity",
                  "CSV with t and xd and/or x (xd missing: derived from x like identify; x "
                  "given: the model follows it, else it integrates xd)");
  simulate->add_option("--out", sim_out, "CSV to write: t,x,xd,xdd,f,state")->required();
  simulate->add_option("--time-column", time_col, "time column [s] (--velocity)")
      ->capture_default_str();
  simulate->add_option("--velocity-column", vel_col, "velocity column [m/s] (--velocity)")
      ->capture_default_str();
  simulate->add_option("--position-column", pos_col, "position column [m] (--velocity)")
      ->capture_default_str();

  CLI::App* report =
      app.add_subcommand("report", "print a model's states and its error on a trial");
  report->add_option("--model", model, "model JSON")->required();
  AddTrialOptions(report, rep_src, "--input", "trial CSV");
  report->add_option("--time-column", time_col, "time column [s] (--input)")->capture_default_str();
  report->add_option("--position-column", pos_col, "position column [m] (--input)")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    err << "skillid: " << msg << " (see skillid --help)\n";
    return core::kExitUsage;
  }
  try {
    if (identify->parsed()) {
      RunIdentify(ia, out, err);
    } else if (simulate->parsed()) {
      RunSimulate(model, sim_src, sim_out, time_col, vel_col, pos_col, out);
    } else if (report->parsed()) {
      RunReport(model, rep_src, time_col, pos_col, out);
    }
  } catch (const core::InputError& e) {
    err << "skillid: " << e.what() << '\n';
    return core::kExitUsage;
  } catch (const std::exception& e) {
    err << "skillid: internal error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

}  // namespace hvt::skillid
