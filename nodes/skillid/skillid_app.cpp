#include "skillid_app.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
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

// A method option of the registry as skillid parsed it.
struct MethodOptionArg {
  id::OptionValue value;
  CLI::Option* option = nullptr;
};

struct IdentifyArgs {
  TrialSource trial;
  std::string out, output_column = "f", regressors = "xdd,xd,x,1", method = "wkm";
  std::string states = "3";
  std::string time_column = "t", position_column = "x";
  int derivative_window = 20;
  int max_states = 6;
  double epsilon_err = 3.5;
  bool quiet = false;
  std::map<std::string, MethodOptionArg> method_options;  ///< by flag
};

// The configuration from the arguments: every registry row's options applied (each method's
// part of the configuration, whichever method runs).
id::IdentifyConfig ConfigFromArgs(const IdentifyArgs& a) {
  id::IdentifyConfig c;
  c.method = a.method;
  c.states = ParseStates(a.states);
  c.regression.output_column = a.output_column;
  c.regression.regressors = SplitComma(a.regressors);
  c.regression.time_column = a.time_column;
  c.regression.position_column = a.position_column;
  c.regression.derivative.half_window = a.derivative_window;
  c.selection.max_states = a.max_states;
  c.selection.epsilon_err = a.epsilon_err;
  for (const auto& row : id::Methods()) {
    for (const auto& o : row.options) {
      const MethodOptionArg& arg = a.method_options.at(o.flag);
      id::OptionValue v = arg.value;
      v.given = arg.option->count() > 0;
      o.apply(v, &c);
    }
  }
  return c;
}

void RunIdentify(const IdentifyArgs& a, std::ostream& out, std::ostream& err) {
  id::IdentifyConfig c = ConfigFromArgs(a);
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

// One state's row of the report: samples, θ, σ², stability and its switching conditions.
std::string StateRow(const id::StateModel& st, int i) {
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
  return row.str();
}

void PrintStates(const id::Model& m, std::ostream& out) {
  std::ostringstream head;
  head << std::left << std::setw(6) << "state" << std::setw(10) << "samples";
  for (const auto& r : m.regressors) head << std::setw(13) << ("theta[" + r + "]");
  head << std::setw(11) << "sigma2" << std::setw(8) << "stable" << std::setw(9) << "passive"
       << "switch";
  out << head.str() << '\n';
  for (int i = 0; i < m.num_states(); ++i) {
    out << StateRow(m.states[static_cast<std::size_t>(i)], i) << '\n';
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
}

// The model run forward along the trial: twice, along the recorded position (the switching
// sees where the trainer really was), and integrating the velocity from the first position as
// the haptic node does — the second is the figure that counts (a model that only replays on
// the recorded position drifts off its thresholds when it runs as the trainer).
void PrintForwardErrors(const id::Model& m, const id::Regression& reg, std::ostream& out) {
  id::SimulationInput in = id::SimulationInputFromRegression(reg, m);
  auto report = [&](const char* what, const id::Model& model, const id::SimulationInput& input) {
    const Eigen::ArrayXd e = (id::Simulate(model, input).force - reg.y).array();
    out << "  run forward " << what << ": mean |e| = " << e.abs().mean()
        << " N, rms = " << std::sqrt(e.square().mean()) << " N, max |e| = " << e.abs().maxCoeff()
        << " N";
    if (m.mean_abs_error > 0.0)
      out << ", " << e.abs().mean() / m.mean_abs_error << "x the identification's";
    out << '\n';
  };
  report("on the recorded position", m, in);
  in.position.resize(0);
  id::Model integrated = m;
  if (reg.position.size() == reg.rows()) integrated.initial_position = reg.position[0];
  report("integrating the velocity (as the node does; this one counts)", integrated, in);
}

// Model error on the given trial: (a) the model run forward along the trial's measured
// trajectory (its own switching), (b) the best state per sample (3.53).
void PrintModelError(const id::Model& m, const id::Regression& reg, const std::string& input_path,
                     std::ostream& out) {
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
    PrintForwardErrors(m, reg, out);
  } else {
    out << "  run forward: not possible (the file has no time/velocity)\n";
  }
  out << "  best state per sample (3.53): mean |e| = " << best_sum / static_cast<double>(n)
      << " N, max = " << best_max << " N\n";
}

struct ReportArgs {
  std::string model, time_column = "t", position_column = "x";
  TrialSource trial;
};

void RunReport(const ReportArgs& a, std::ostream& out) {
  const id::Model m = id::LoadModel(a.model);
  bool fixed = false;
  const id::CsvTable table = LoadTrial(a.trial, a.time_column, "--input", &fixed, out);
  const std::string input_path = fixed ? a.trial.record : a.trial.input;
  id::RegressionConfig rc;
  rc.output_column = fixed ? "f" : m.output;
  rc.regressors = m.regressors;
  rc.time_column = fixed ? "t" : a.time_column;
  rc.position_column = fixed ? "x" : a.position_column;
  rc.derivative = m.derivative;
  const id::Regression reg = id::BuildRegression(table, rc);

  out << "model " << a.model << ": method " << m.method << ", " << m.num_states()
      << " states, output " << m.output << ", mean |e| on its trial " << m.mean_abs_error
      << " N, log-likelihood " << m.loglik << "\n\n";
  PrintStates(m, out);
  PrintModelError(m, reg, input_path, out);
}

// The registry's method options, one CLI option per flag: a flag in several rows once, with its
// first row's help and default and the methods that have it.
void AddMethodOptions(CLI::App* cmd, std::map<std::string, MethodOptionArg>* args) {
  using Kind = id::MethodOption::Kind;
  std::vector<id::MethodOption> options;
  std::map<std::string, std::string> users;  // flag -> "kmeans, wkm"
  for (const auto& row : id::Methods()) {
    for (const auto& o : row.options) {
      std::string& u = users[o.flag];
      if (u.empty()) options.push_back(o);
      u += (u.empty() ? "" : ", ") + row.name;
    }
  }
  for (const auto& o : options) {
    MethodOptionArg& arg = (*args)[o.flag];
    arg.value = o.default_value;
    id::OptionValue& v = arg.value;
    const std::string help = o.help + " (for " + users[o.flag] + ")";
    CLI::Option* opt = nullptr;
    switch (o.kind) {
      case Kind::kFlag:
        opt = cmd->add_flag(o.flag, v.flag, help);
        break;
      case Kind::kPositiveInt:
        opt = cmd->add_option(o.flag, v.integer, help)->check(CLI::PositiveNumber);
        break;
      case Kind::kNonNegativeInt:
        opt = cmd->add_option(o.flag, v.integer, help)->check(CLI::NonNegativeNumber);
        break;
      case Kind::kSeed:
        opt = cmd->add_option(o.flag, v.seed, help)->check(cli::NonNegativeInteger());
        break;
      case Kind::kNumber:
        opt = cmd->add_option(o.flag, v.number, help);
        break;
      case Kind::kChoice:
        opt = cmd->add_option(o.flag, v.text, help)->check(CLI::IsMember(o.choices));
        break;
    }
    if (o.show_default && o.kind != Kind::kFlag) opt->capture_default_str();
    arg.option = opt;
  }
}

std::string MethodHelp() {
  std::string help = "identification method:";
  for (const auto& row : id::Methods()) help += " " + row.name + " = " + row.description + ";";
  help.pop_back();
  return help;
}

CLI::App* AddIdentify(CLI::App& app, IdentifyArgs& ia) {
  CLI::App* identify = app.add_subcommand("identify", "identify a trainer model from a trial");
  AddTrialOptions(identify, ia.trial, "--input", "trial CSV (header row, e.g. t,x,f; t in s)");
  identify->add_option("--output-column", ia.output_column, "measured force column (--input)")
      ->capture_default_str();
  identify
      ->add_option("--regressors", ia.regressors,
                   "comma list of regressors: xdd, xd, x, 1 or CSV column names (max 4)")
      ->capture_default_str();
  identify->add_option("--method", ia.method, MethodHelp())
      ->check(CLI::IsMember(id::MethodNames()))
      ->capture_default_str();
  identify
      ->add_option("--states", ia.states,
                   "number of states N, or auto (error + intensity "
                   "analysis over 1..--max-states)")
      ->capture_default_str();
  AddMethodOptions(identify, &ia.method_options);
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
  identify->add_flag("--quiet", ia.quiet, "no progress line on stderr");
  identify->add_option("--out", ia.out, "model JSON to write")->required();
  return identify;
}

struct SimulateArgs {
  std::string model, out, time_column = "t", velocity_column = "xd", position_column = "x";
  TrialSource trial;
};

CLI::App* AddSimulate(CLI::App& app, SimulateArgs& sa) {
  CLI::App* simulate =
      app.add_subcommand("simulate", "run a model forward along a velocity profile");
  simulate->add_option("--model", sa.model, "model JSON")->required();
  AddTrialOptions(simulate, sa.trial, "--velocity",
                  "CSV with t and xd and/or x (xd missing: derived from x like identify; x "
                  "given: the model follows it, else it integrates xd)");
  simulate->add_option("--out", sa.out, "CSV to write: t,x,xd,xdd,f,state")->required();
  simulate->add_option("--time-column", sa.time_column, "time column [s] (--velocity)")
      ->capture_default_str();
  simulate
      ->add_option("--velocity-column", sa.velocity_column, "velocity column [m/s] (--velocity)")
      ->capture_default_str();
  simulate->add_option("--position-column", sa.position_column, "position column [m] (--velocity)")
      ->capture_default_str();
  return simulate;
}

CLI::App* AddReport(CLI::App& app, ReportArgs& ra) {
  CLI::App* report =
      app.add_subcommand("report", "print a model's states and its error on a trial");
  report->add_option("--model", ra.model, "model JSON")->required();
  AddTrialOptions(report, ra.trial, "--input", "trial CSV");
  report->add_option("--time-column", ra.time_column, "time column [s] (--input)")
      ->capture_default_str();
  report->add_option("--position-column", ra.position_column, "position column [m] (--input)")
      ->capture_default_str();
  return report;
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
  SimulateArgs sa;
  ReportArgs ra;
  CLI::App* identify = AddIdentify(app, ia);
  CLI::App* simulate = AddSimulate(app, sa);
  CLI::App* report = AddReport(app, ra);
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
      RunSimulate(sa.model, sa.trial, sa.out, sa.time_column, sa.velocity_column,
                  sa.position_column, out);
    } else if (report->parsed()) {
      RunReport(ra, out);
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
