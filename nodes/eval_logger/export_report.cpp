#include "export_report.hpp"

#include <matio.h>
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "hvt/core/input_file.hpp"
#include "hvt/evaluation/distance.hpp"
#include "hvt/identification/ssimp.hpp"
#include "hvt/plot/svg_plot.hpp"
#include "store.hpp"

namespace hvt::eval_logger {
namespace {

// Text columns added to every trial row in export and report: the role's name and the verdict
// (a trainer's own trial and a trial that started in contact are not judged).
constexpr const char* kTrialLabels =
    "CASE role WHEN 0 THEN 'student' WHEN 1 THEN 'trainer' WHEN 2 THEN 'model' ELSE 'unknown' "
    "END AS role_name, CASE WHEN flags & 2048 OR role IN (1, 2) THEN 'trainer (reference, not "
    "judged)' WHEN flags "
    "& 512 THEN 'started in contact (not valid, not judged)' WHEN skillful = 1 THEN 'skillful' "
    "ELSE 'not skillful' END AS verdict";

using plot::Plot;
using plot::RenderSvg;
using plot::Series;

std::string Quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

void MakeDir(const std::string& dir, const std::string& flag) {
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    throw core::InputError(flag + ": cannot create folder '" + dir + "': " + std::strerror(errno));
  }
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw core::InputError("cannot write '" + path + "'");
}

std::string Csv(const QueryResult& r) {
  std::ostringstream o;
  for (std::size_t c = 0; c < r.columns.size(); ++c) o << (c ? "," : "") << r.columns[c];
  o << "\n";
  for (const auto& row : r.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      o << (c ? "," : "");
      if (r.types[c] == SQLITE_TEXT) {
        o << '"';
        for (char ch : row[c]) o << (ch == '"' ? std::string("\"\"") : std::string(1, ch));
        o << '"';
      } else {
        o << row[c];
      }
    }
    o << "\n";
  }
  return o.str();
}

double ToDouble(const std::string& s) {
  if (s.empty()) return std::nan("");  // NULL (a stored NaN)
  return std::strtod(s.c_str(), nullptr);
}

void WriteMatStruct(mat_t* mat, const std::string& name, const QueryResult& r) {
  std::vector<const char*> fields;
  for (const auto& c : r.columns) fields.push_back(c.c_str());
  size_t one[2] = {1, 1};
  matvar_t* st = Mat_VarCreateStruct(name.c_str(), 2, one, fields.data(),
                                     static_cast<unsigned>(fields.size()));
  const std::size_t n = r.rows.size();
  for (std::size_t c = 0; c < r.columns.size(); ++c) {
    size_t dims[2] = {n, 1};
    matvar_t* f = nullptr;
    if (r.types[c] == SQLITE_TEXT) {
      f = Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const std::string& s = r.rows[i][c];
        size_t cd[2] = {1, s.size()};
        matvar_t* cell =
            Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, cd, const_cast<char*>(s.data()), 0);
        Mat_VarSetCell(f, static_cast<int>(i), cell);
      }
    } else {
      std::vector<double> v(n);
      for (std::size_t i = 0; i < n; ++i) v[i] = ToDouble(r.rows[i][c]);
      f = Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, v.data(), 0);
    }
    Mat_VarSetStructFieldByName(st, r.columns[c].c_str(), 0, f);
  }
  const int rc = Mat_VarWrite(mat, st, MAT_COMPRESSION_NONE);
  Mat_VarFree(st);
  if (rc != 0) throw core::InputError("--out: cannot write variable '" + name + "'");
}

// (5.12) and (5.2) of every trial against the reference trial; one CSV row per trial.
std::string ModelDistances(Store& store, const QueryResult& trials,
                           const std::map<std::string, int>& col, const ReportOptions& o) {
  struct Fit {
    bool ok = false;
    std::string why;
    identification::Model model;
    identification::Regression reg;
  };
  identification::RegressionConfig rc;
  identification::SsImpConfig sc;
  sc.restarts = 3;
  auto fit = [&](const std::vector<std::string>& row) {
    Fit f;
    try {
      const int64_t start = std::stoll(row[col.at("start_ns")]);
      const int64_t stop = std::stoll(row[col.at("stop_ns")]);
      const double from = ToDouble(row[col.at("T_simstart")]);
      const double stop_s = ToDouble(row[col.at("T_simstop")]);
      const double to = std::isfinite(stop_s) ? stop_s : (stop - start) * 1e-9;
      if (!std::isfinite(from)) throw core::InputError("no T_simstart");
      const auto samples = store.TrialSamples(row[col.at("user_name")], start, stop, o.drill_axis);
      f.reg = evaluation::TrialRegression(samples, from, to, rc);
      f.model = identification::IdentifySsImp(f.reg, rc, o.model_states, sc);
      f.ok = true;
    } catch (const std::exception& e) {
      f.why = e.what();
      for (char& ch : f.why) ch = ch == ',' || ch == '\n' ? ';' : ch;
    }
    return f;
  };
  // Reference: the last finished trial of a trainer (role 1).
  const std::vector<std::string>* ref_row = nullptr;
  for (const auto& row : trials.rows) {
    if (row[col.at("role")] == "1" && row[col.at("finished")] == "1") ref_row = &row;
  }
  std::ostringstream o_csv;
  o_csv << "user_name,trial,hmm_distance";
  for (int j = 1; j <= o.model_states; ++j) o_csv << ",state" << j << "_distance";
  o_csv << ",note\n";
  if (!ref_row) {
    o_csv << ",,,no finished trainer trial to compare with\n";
    return o_csv.str();
  }
  const Fit ref = fit(*ref_row);
  for (const auto& row : trials.rows) {
    o_csv << row[col.at("user_name")] << "," << row[col.at("trial")];
    const Fit f = fit(row);
    if (!ref.ok || !f.ok) {
      o_csv << ",";
      for (int j = 0; j < o.model_states; ++j) o_csv << ",";
      o_csv << "," << (ref.ok ? f.why : "reference: " + ref.why) << "\n";
      continue;
    }
    try {
      const double hmm = evaluation::SymmetricHmmDistance(ref.model, ref.reg, f.model, f.reg);
      const std::vector<double> d = evaluation::ModelParameterDistance(ref.model, f.model);
      o_csv << "," << hmm;
      for (double v : d) o_csv << "," << v;
      o_csv << ",\n";
    } catch (const std::exception& e) {
      o_csv << ",";
      for (int j = 0; j < o.model_states; ++j) o_csv << ",";
      o_csv << "," << e.what() << "\n";
    }
  }
  return o_csv.str();
}

}  // namespace

std::size_t Export(const ExportOptions& o) {
  if (o.format != "csv" && o.format != "mat") {
    throw core::InputError("--format '" + o.format + "'; accepted: csv | mat");
  }
  if (o.out.empty()) throw core::InputError("--out is required");
  Store store(o.db_path, Store::Mode::kRead);
  sqlite3* db = store.db();
  const std::string user_t = o.user.empty() ? "" : " AND t.user_name=" + Quote(o.user);
  if (!o.user.empty()) {
    const QueryResult found =
        Query(db, "SELECT EXISTS(SELECT 1 FROM haptic_state WHERE user_name=" + Quote(o.user) +
                      ") OR EXISTS(SELECT 1 FROM trial WHERE user_name=" + Quote(o.user) + ")");
    if (found.rows[0][0] == "0") {
      const QueryResult users = Query(
          db, "SELECT DISTINCT user_name FROM haptic_state UNION SELECT user_name FROM trial");
      std::string names;
      for (const auto& row : users.rows)
        names += (names.empty() ? "" : ", ") + core::Printable(row[0]);
      throw core::InputError("--user '" + core::Printable(o.user) + "': no such user in '" +
                             o.db_path + "'" +
                             (names.empty() ? " (it has no users)" : " (users: " + names + ")"));
    }
  }
  std::string states, contacts, events, trials;
  if (o.trial) {
    const std::string t = std::to_string(*o.trial);
    const QueryResult found = Query(db, "SELECT COUNT(*) FROM trial t WHERE t.trial=" + t + user_t);
    if (found.rows[0][0] == "0") {
      const QueryResult range = Query(db, "SELECT MIN(trial), MAX(trial) FROM trial");
      throw core::InputError("--trial " + t + ": no such trial in '" + o.db_path + "'" +
                             (range.rows[0][0].empty()
                                  ? " (it has no trials)"
                                  : " (trials " + range.rows[0][0] + "-" + range.rows[0][1] + ")"));
    }
    states =
        "SELECT t.trial AS trial, (h.send_ns - t.start_ns) * 1e-9 AS trial_time, h.* FROM "
        "haptic_state h JOIN trial t ON h.user_name=t.user_name AND h.send_ns BETWEEN "
        "t.start_ns AND t.stop_ns WHERE t.trial=" +
        t + user_t + " ORDER BY h.user_name, h.send_ns";
    contacts =
        "SELECT DISTINCT c.* FROM contact c JOIN trial t ON c.send_ns BETWEEN t.start_ns AND "
        "t.stop_ns WHERE t.trial=" +
        t + user_t + " ORDER BY c.id";
    events = "SELECT * FROM trial_event t WHERE t.trial=" + t + user_t + " ORDER BY id";
    trials = std::string("SELECT *, ") + kTrialLabels + " FROM trial t WHERE t.trial=" + t +
             user_t + " ORDER BY id";
  } else {
    const std::string w = o.user.empty() ? "" : " WHERE user_name=" + Quote(o.user);
    states = "SELECT * FROM haptic_state" + w + " ORDER BY id";
    contacts = "SELECT * FROM contact ORDER BY id";
    events = "SELECT * FROM trial_event" + w + " ORDER BY id";
    trials = std::string("SELECT *, ") + kTrialLabels + " FROM trial" + w + " ORDER BY id";
  }
  const std::vector<std::pair<std::string, QueryResult>> tables = {
      {"haptic_state", Query(db, states)},
      {"contact", Query(db, contacts)},
      {"trial_event", Query(db, events)},
      {"trial", Query(db, trials)}};
  if (o.format == "csv") {
    MakeDir(o.out, "--out");
    for (const auto& [name, r] : tables) WriteText(o.out + "/" + name + ".csv", Csv(r));
  } else {
    mat_t* mat = Mat_CreateVer(o.out.c_str(), nullptr, MAT_FT_MAT5);
    if (!mat) throw core::InputError("--out: cannot write '" + o.out + "'");
    try {
      for (const auto& [name, r] : tables) WriteMatStruct(mat, name, r);
    } catch (...) {
      Mat_Close(mat);
      throw;
    }
    Mat_Close(mat);
  }
  return tables[0].second.rows.size();
}

namespace {

/// The trial rows of a report with their columns by name.
struct TrialTable {
  const QueryResult& q;
  std::map<std::string, int> col;
  explicit TrialTable(const QueryResult& r) : q(r) {
    for (std::size_t c = 0; c < r.columns.size(); ++c) col[r.columns[c]] = static_cast<int>(c);
  }
  const std::string& At(const std::vector<std::string>& row, const char* name) const {
    return row[col.at(name)];
  }
  double Num(const std::vector<std::string>& row, const char* name) const {
    return ToDouble(At(row, name));
  }
};

/// One picture of the report: its file beside report.html and what it shows.
struct Picture {
  std::string file, caption;
};

std::string F4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The columns of the trial table after user, role, trial, closed by, flags, lost samples, L,
// verdict (the evaluation's figures, thesis §5.3 eq. 5.3–5.10).
const char* const kFigureColumns[] = {"distance",   "F_w",          "F_dr",     "v_w",
                                      "v_dr",       "T_w",          "T_cor",    "T_dr",
                                      "T_simstart", "T_drillstart", "T_simstop"};
const char* const kTableHeader[] = {
    "user",      "role",     "trial",      "closed by",    "flags",     "lost samples", "L [%]",
    "verdict",   "D_ts",     "F_w [N]",    "F_dr [N]",     "v_w [m/s]", "v_dr [m/s]",   "T_w [s]",
    "T_cor [s]", "T_dr [s]", "T_simstart", "T_drillstart", "T_simstop"};

/// A row of the trial table as the cells printed in report.md and report.html.
std::vector<std::string> TableCells(const TrialTable& t, const std::vector<std::string>& row) {
  std::vector<std::string> c = {
      t.At(row, "user_name"),        t.At(row, "role_name"), t.At(row, "trial"),
      t.At(row, "closed_by"),        t.At(row, "flags"),     t.At(row, "missing_samples"),
      F4(t.Num(row, "skill_level")), t.At(row, "verdict")};
  for (const char* k : kFigureColumns) c.push_back(F4(t.Num(row, k)));
  return c;
}

/// skill_level.svg and distance.svg: L and D_ts per trial and user (Fig. 5.4 bar chart).
std::vector<Picture> WriteSessionPictures(const TrialTable& t, const ReportOptions& o) {
  std::map<std::string, Series> L, D;
  for (const auto& row : t.q.rows) {
    const std::string& u = t.At(row, "user_name");
    Series& l = L[u];
    l.name = t.At(row, "role") == "0" ? u : u + " (" + t.At(row, "role_name") + ", not judged)";
    l.bars = true;
    l.x.push_back(t.Num(row, "trial"));
    l.y.push_back(t.Num(row, "skill_level"));
    Series& d = D[u];
    d.name = l.name;
    d.x.push_back(t.Num(row, "trial"));
    d.y.push_back(t.Num(row, "distance"));
  }
  Plot pl{"Skill level L per trial (eq. 5.3)", "trial", "L [%]", {}, {}};
  pl.h_lines.push_back({o.skillful_percent, "skillful"});
  for (auto& [u, s] : L) pl.series.push_back(s);
  WriteText(o.out + "/skill_level.svg", RenderSvg(pl));
  Plot pd{"Weighted distance to the trainer D_ts (eq. 5.10)", "trial", "D_ts", {}, {}};
  for (auto& [u, s] : D) pd.series.push_back(s);
  WriteText(o.out + "/distance.svg", RenderSvg(pd));
  return {{"skill_level.svg", pl.title}, {"distance.svg", pd.title}};
}

/// Fig. 5.4: force and drill position of the previous and the last trial of the student with
/// the most trials (role 0), else of any user.
std::vector<Picture> WriteLastTrialPictures(sqlite3* db, const TrialTable& t,
                                            const ReportOptions& o) {
  std::map<std::string, std::vector<const std::vector<std::string>*>> by_user;
  for (const auto& row : t.q.rows) by_user[t.At(row, "user_name")].push_back(&row);
  std::string who;
  std::size_t most = 0;
  for (const auto& [u, rows] : by_user) {
    const bool student = !rows.empty() && t.At(*rows[0], "role") == "0";
    if (rows.size() > most || (student && rows.size() == most)) {
      who = u;
      most = rows.size();
    }
  }
  Plot pf{
      "Thrust force, previous and last trial of " + who, "trial time [s]", "thrust [N]", {}, {}};
  pf.h_lines = {{o.f_min_N, "f_min"}, {o.f_max_N, "f_max"}};
  Plot pp{"Drill depth, previous and last trial of " + who, "trial time [s]", "depth [m]", {}, {}};
  if (!who.empty()) {
    const auto& rows = by_user[who];
    for (std::size_t k = rows.size() >= 2 ? rows.size() - 2 : 0; k < rows.size(); ++k) {
      const auto& row = *rows[k];
      const QueryResult s =
          Query(db, "SELECT (send_ns - " + t.At(row, "start_ns") +
                        ") * 1e-9, fz, progress FROM "
                        "haptic_state WHERE user_name=" +
                        Quote(who) + " AND send_ns BETWEEN " + t.At(row, "start_ns") + " AND " +
                        t.At(row, "stop_ns") + " ORDER BY send_ns");
      Series f{"trial " + t.At(row, "trial"), {}, {}, false}, p = f;
      for (const auto& r : s.rows) {
        f.x.push_back(ToDouble(r[0]));
        f.y.push_back(ToDouble(r[1]));
        p.x.push_back(ToDouble(r[0]));
        p.y.push_back(ToDouble(r[2]));
      }
      pf.series.push_back(f);
      pp.series.push_back(p);
    }
  }
  WriteText(o.out + "/force_last_trials.svg", RenderSvg(pf));
  WriteText(o.out + "/depth_last_trials.svg", RenderSvg(pp));
  return {{"force_last_trials.svg", pf.title}, {"depth_last_trials.svg", pp.title}};
}

constexpr const char* kVerdictNote =
    "a trainer's or trainer model's own trial (flag 2048) is the reference, evaluated "
    "but not judged; a trial that started in contact (flag 512) is not a valid trial and "
    "not judged. Flags: 1 no T_simstop, 2 no TRIAL_START, 4 duplicate event, 8 events out "
    "of order, 16 non-finite samples, 32 superseded, 64 no contact, 128 samples lost, 256 "
    "closed by the logger's time limit, 512 started in contact, 1024 evaluated before all "
    "its samples were in, 2048 trainer.";

std::string RowCounts(sqlite3* db) {
  const QueryResult counts =
      Query(db,
            "SELECT (SELECT COUNT(*) FROM haptic_state), (SELECT COUNT(*) FROM contact), "
            "(SELECT COUNT(*) FROM trial_event), (SELECT COALESCE(SUM(missing),0) FROM "
            "sequence_gap)");
  return "Rows: " + counts.rows[0][0] + " haptic states, " + counts.rows[0][1] + " contacts, " +
         counts.rows[0][2] + " trial events; samples lost (sequence gaps): " + counts.rows[0][3] +
         ".";
}

std::string MarkdownReport(const TrialTable& t, const std::string& counts, const ReportOptions& o) {
  std::ostringstream md;
  md << "# Session report\n\nDatabase: `" << o.db_path << "`\n\n" << counts << "\n\n|";
  for (const char* h : kTableHeader) md << " " << h << " |";
  md << "\n|";
  for (std::size_t i = 0; i < std::size(kTableHeader); ++i) md << "---|";
  md << "\n";
  for (const auto& row : t.q.rows) {
    md << "|";
    for (const std::string& c : TableCells(t, row)) md << " " << c << " |";
    md << "\n";
  }
  md << "\nVerdict: a student's trial is skillful when L ≥ " << F4(o.skillful_percent) << " %; "
     << kVerdictNote << "\n";
  md << "\nPictures: skill_level.svg, distance.svg, force_last_trials.svg, "
        "depth_last_trials.svg.\n";
  if (o.model_states > 0) {
    md << "\nModel distances (SS-Imp, " << o.model_states
       << " states; eq. 5.12 per state and the symmetrised HMM distance 5.2 to the last "
          "finished trainer trial): model_distance.csv.\n";
  }
  return md.str();
}

std::string Html(const std::string& s) { return plot::EscapeMarkup(s); }

/// report.html: the same table and notes as report.md, and every picture (linked, beside it).
std::string HtmlReport(const TrialTable& t, const std::string& counts,
                       const std::vector<Picture>& pictures, const ReportOptions& o) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<title>Session report</title>\n<style>\n"
       "body{font-family:sans-serif;margin:1.5em;color:#222}\n"
       "table{border-collapse:collapse;font-size:13px}\n"
       "th,td{border:1px solid #ccc;padding:3px 6px;text-align:right}\n"
       "th{background:#f3f3f3}td.text{text-align:left}\n"
       "figure{display:inline-block;margin:0.5em}figcaption{font-size:13px;color:#555}\n"
       "img{max-width:100%;border:1px solid #ddd}\n</style>\n</head>\n<body>\n"
       "<h1>Session report</h1>\n<p>Database: <code>"
    << Html(o.db_path) << "</code></p>\n<p>" << Html(counts) << "</p>\n<h2>Trials</h2>\n"
    << "<table id=\"trials\">\n<tr>";
  for (const char* c : kTableHeader) h << "<th>" << Html(c) << "</th>";
  h << "</tr>\n";
  for (const auto& row : t.q.rows) {
    const std::vector<std::string> cells = TableCells(t, row);
    h << "<tr>";
    for (std::size_t i = 0; i < cells.size(); ++i) {
      h << (i < 2 || i == 3 || i == 7 ? "<td class=\"text\">" : "<td>") << Html(cells[i])
        << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n<p>Verdict: a student's trial is skillful when L ≥ " << F4(o.skillful_percent)
    << " %; " << Html(kVerdictNote) << "</p>\n<h2>Pictures</h2>\n";
  for (const Picture& p : pictures) {
    h << "<figure><a href=\"" << p.file << "\"><img src=\"" << p.file << "\" alt=\""
      << Html(p.caption) << "\" width=\"800\" height=\"450\"></a><figcaption>" << Html(p.caption)
      << "</figcaption></figure>\n";
  }
  h << "<p>The trials as CSV: <a href=\"trials.csv\">trials.csv</a>.";
  if (o.model_states > 0) {
    h << " Model distances (SS-Imp, " << o.model_states
      << " states; eq. 5.12 per state and the symmetrised HMM distance 5.2 to the last finished "
         "trainer trial): <a href=\"model_distance.csv\">model_distance.csv</a>.";
  }
  h << "</p>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace

std::size_t Report(const ReportOptions& o) {
  if (o.out.empty()) throw core::InputError("--out is required");
  Store store(o.db_path, Store::Mode::kRead);
  sqlite3* db = store.db();
  const QueryResult trials = Query(
      db, std::string("SELECT *, ") + kTrialLabels + " FROM trial ORDER BY user_name, trial, id");
  MakeDir(o.out, "--out");
  WriteText(o.out + "/trials.csv", Csv(trials));
  const TrialTable t(trials);
  std::vector<Picture> pictures = WriteSessionPictures(t, o);
  for (Picture& p : WriteLastTrialPictures(db, t, o)) pictures.push_back(std::move(p));
  if (o.model_states > 0) {
    WriteText(o.out + "/model_distance.csv", ModelDistances(store, trials, t.col, o));
  }
  const std::string counts = RowCounts(db);
  WriteText(o.out + "/report.md", MarkdownReport(t, counts, o));
  WriteText(o.out + "/report.html", HtmlReport(t, counts, pictures, o));
  return trials.rows.size();
}

}  // namespace hvt::eval_logger
