// skillid: integration tests that run the real binary (exit codes, one-line errors) and a few
// in-process calls of RunSkillid.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "hvt/identification/identify.hpp"
#include "skillid_app.hpp"

namespace hvt::skillid {
namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A directory per test: ctest runs the tests of this file in parallel.
std::string Dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ::testing::TempDir() + "/skillid_" + info->name();
  std::system(("mkdir -p '" + dir + "'").c_str());
  return dir;
}

Result RunBinary(const std::string& args) {
  const std::string o = Dir() + "/skillid_out.txt", e = Dir() + "/skillid_err.txt";
  const std::string cmd = std::string(SKILLID_PATH) + " " + args + " >" + o + " 2>" + e;
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(o);
  r.err = Slurp(e);
  return r;
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = Dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The switching ARX example as a CSV (t = sample index, x, f).
std::string ArxCsv(unsigned seed = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-4.0, 4.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<double> x(50);
  for (auto& v : x) v = ux(rng);
  std::sort(x.begin(), x.end());
  std::ostringstream s;
  s.precision(17);
  s << "t,x,f\n";
  for (int k = 0; k < 50; ++k) {
    const double xv = x[static_cast<std::size_t>(k)];
    const double y = xv <= -1 ? 5 * xv + 2 : (xv < 2 ? -2 * xv : xv + 7);
    s << k << ',' << xv << ',' << y + noise(rng) << '\n';
  }
  return s.str();
}

void ExpectUsageError(const Result& r, const std::string& fragment) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_EQ(r.err.rfind("skillid: ", 0), 0u) << r.err;
}

const char* kIdentify = "identify --regressors x,1 --states 3 --window 1 --quiet ";

TEST(SkillidCli, HelpExplainsTheSubcommandsAndExitsZero) {
  const Result r = RunBinary("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("identify"), std::string::npos);
  EXPECT_NE(r.out.find("simulate"), std::string::npos);
  const Result s = RunBinary("identify --help");
  EXPECT_EQ(s.code, 0);
  EXPECT_NE(s.out.find("--neighbors"), std::string::npos);
}

TEST(SkillidCli, NoSubcommandIsAUsageError) { ExpectUsageError(RunBinary(""), "subcommand"); }

TEST(SkillidCli, UnknownMethodNamesTheFlagAndAcceptedValues) {
  const std::string in = Write("arx.csv", ArxCsv());
  ExpectUsageError(RunBinary(std::string(kIdentify) + "--method foo --input " + in + " --out " +
                             Dir() + "/m.json"),
                   "--method");
}

TEST(SkillidCli, BadStatesValueIsAUsageError) {
  const std::string in = Write("arx.csv", ArxCsv());
  ExpectUsageError(
      RunBinary("identify --states many --input " + in + " --out " + Dir() + "/m.json"),
      "--states: 'many' is not a positive number or 'auto'");
}

TEST(SkillidCli, MissingFileNamesTheFile) {
  ExpectUsageError(RunBinary(std::string(kIdentify) + "--input /nonexistent/trial.csv --out " +
                             Dir() + "/m.json"),
                   "cannot read '/nonexistent/trial.csv': No such file or directory");
}

TEST(SkillidCli, BinaryOrFolderInputIsOneLineWithoutRawBytes) {
  std::string bytes =
      "\x7f"
      "ELF\x02\x01";
  for (int i = 0; i < 600; ++i) bytes += static_cast<char>((i * 131) % 256);
  for (int i = 0; i < 8; ++i) bytes += "\n\x01\x02,\x03";
  const std::string bin = Write("trial.bin", bytes);
  const std::string out = " --out " + Dir() + "/m.json";
  for (const char* flag : {"--input ", "--record "}) {
    const Result r = RunBinary(std::string(kIdentify) + flag + bin + out);
    ExpectUsageError(r, "is not a text file");
    for (char c : r.err) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c < 0x7f)) << r.err;
  }
  ExpectUsageError(RunBinary(std::string(kIdentify) + "--input " + Dir() + out), "is a directory");
}

TEST(SkillidCli, NegativeSeedIsAUsageError) {
  const std::string in = Write("arx.csv", ArxCsv());
  ExpectUsageError(
      RunBinary(std::string(kIdentify) + "--seed -5 --input " + in + " --out " + Dir() + "/m.json"),
      "--seed");
}

TEST(SkillidCli, MissingColumnNamesTheColumn) {
  const std::string in = Write("nof.csv", "t,x\n0,1\n1,2\n");
  ExpectUsageError(
      RunBinary(std::string(kIdentify) + "--input " + in + " --out " + Dir() + "/m.json"),
      "missing column 'f' (columns: t,x)");
}

TEST(SkillidCli, NonNumericCellNamesRowAndColumn) {
  const std::string in = Write("bad.csv", "t,x,f\n0,1,2\n1,two,3\n");
  ExpectUsageError(
      RunBinary(std::string(kIdentify) + "--input " + in + " --out " + Dir() + "/m.json"),
      "row 2 (line 3), column 'x': 'two' is not a number");
}

TEST(SkillidCli, NanAndInfAreRejected) {
  const std::string in = Write("nan.csv", "t,x,f\n0,1,2\n1,2,NaN\n");
  ExpectUsageError(
      RunBinary(std::string(kIdentify) + "--input " + in + " --out " + Dir() + "/m.json"),
      "column 'f': 'NaN' is not finite");
  const std::string in2 = Write("inf.csv", "t,x,f\n0,inf,2\n");
  ExpectUsageError(
      RunBinary(std::string(kIdentify) + "--input " + in2 + " --out " + Dir() + "/m.json"),
      "not finite");
}

TEST(SkillidCli, NonIncreasingTimeNamesTheRow) {
  const std::string in = Write("time.csv", "t,x,f\n0,1,2\n0.5,2,3\n0.5,3,4\n");
  ExpectUsageError(RunBinary("identify --regressors xd,x,1 --states 1 --quiet --input " + in +
                             " --out " + Dir() + "/m.json"),
                   "row 3, column 't'");
}

TEST(SkillidCli, TooFewSamplesForRegressorsTimesStates) {
  const std::string in = Write("few.csv", "t,x,f\n0,1,2\n1,2,3\n2,3,5\n3,4,4\n4,5,6\n");
  ExpectUsageError(
      RunBinary(std::string(kIdentify) + "--input " + in + " --out " + Dir() + "/m.json"),
      "5 samples are fewer than 2 regressors x 3 states");
}

TEST(SkillidCli, SingularLocalDatasetNamesTheRow) {
  std::ostringstream s;
  s << "t,x,f\n";
  for (int k = 0; k < 60; ++k)
    s << k << ',' << (k < 30 ? 0.05 : 0.05 + 0.001 * (k - 29)) << ',' << 1 + 0.01 * (k % 7) << '\n';
  const std::string in = Write("still.csv", s.str());
  ExpectUsageError(RunBinary(std::string(kIdentify) + "--method wkm --neighbors 10 --input " + in +
                             " --out " + Dir() + "/m.json"),
                   "row 1: the local dataset");
}

TEST(SkillidCli, BadModelFileIsAUsageError) {
  const std::string model = Write("bad_model.json", "{\"format\": 1}");
  const std::string in = Write("arx.csv", ArxCsv());
  ExpectUsageError(RunBinary("report --model " + model + " --input " + in), "field 'format'");
}

TEST(SkillidCli, IdentifyReportSimulateEndToEnd) {
  const std::string in = Write("arx_e2e.csv", ArxCsv(2));
  const std::string model = Dir() + "/arx_model.json";
  for (const char* method : {"wkm", "ssimp", "kmeans"}) {
    const Result r = RunBinary(std::string(kIdentify) + "--method " + method + " --input " + in +
                               " --out " + model);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(Slurp(model).find("\"segments\""), std::string::npos);
    const Result rep = RunBinary("report --model " + model + " --input " + in);
    ASSERT_EQ(rep.code, 0) << rep.err;
    EXPECT_NE(rep.out.find("theta[x]"), std::string::npos);
    EXPECT_NE(rep.out.find("best state per sample"), std::string::npos);
  }
  // simulate: t and xd; the model integrates x from its initial position.
  std::ostringstream v;
  v << "t,xd\n";
  for (int k = 0; k < 50; ++k) v << k << ",0.16\n";
  const std::string vel = Write("vel.csv", v.str());
  const std::string fout = Dir() + "/f.csv";
  const Result sim =
      RunBinary("simulate --model " + model + " --velocity " + vel + " --out " + fout);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::string f = Slurp(fout);
  EXPECT_EQ(f.rfind("t,x,xd,xdd,f,state\n", 0), 0u);
  EXPECT_EQ(std::count(f.begin(), f.end(), '\n'), 51);
}

const std::string kWallRecord = std::string(HVT_IDENT_TESTDATA_DIR) + "/wall_bounce_record.csv";

double ReportNumber(const std::string& report, const std::string& key) {
  const std::size_t at = report.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::stod(report.substr(at + key.size()));
}

TEST(SkillidCli, IdentifiesAHapticNodeRecordAsItIsAndItsForwardRunFollowsIt) {
  // The wall-contact record of the product (haptic_node --record), no conversion by hand.
  const std::string model = Dir() + "/wall.json";
  const Result id = RunBinary("identify --record " + kWallRecord +
                              " --force rendered --regressors xd,x,1 --method wkm --states 2 "
                              "--time ticks --quiet --out " +
                              model);
  ASSERT_EQ(id.code, 0) << id.err;
  EXPECT_NE(id.out.find("axis z (position z, velocity vz, force fdz), time from seq"),
            std::string::npos)
      << id.out;
  // The simulated display integrates one period per tick: its record's time base is ticks.
  const Result rep = RunBinary("report --model " + model + " --record " + kWallRecord +
                               " --force rendered --time ticks");
  ASSERT_EQ(rep.code, 0) << rep.err;
  const double ident = ReportNumber(rep.out, "mean |e| on its trial ");
  const double along = ReportNumber(rep.out, "run forward on the recorded position: mean |e| = ");
  const double integrated =
      ReportNumber(rep.out,
                   "run forward integrating the velocity (as the node does; this one counts): mean "
                   "|e| = ");
  EXPECT_GT(ident, 0.0);
  EXPECT_LE(along, 3.0 * ident) << rep.out;
  EXPECT_LE(integrated, 3.0 * ident) << rep.out;
  EXPECT_NE(rep.out.find("at x <= "), std::string::npos);  // into the wall: falling
  EXPECT_NE(rep.out.find("at x >= "), std::string::npos);  // out of it: rising
  // simulate on the record (tick time), and on a reference with x only: xd derived like
  // identify.
  const std::string fout = Dir() + "/f.csv";
  const Result sim = RunBinary("simulate --model " + model + " --record " + kWallRecord +
                               " --force rendered --time ticks --out " + fout);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::string frec = Slurp(fout);
  EXPECT_EQ(std::count(frec.begin(), frec.end(), '\n'), 4001);
  std::ostringstream ref;
  ref << "t,x\n";
  for (int k = 0; k < 100; ++k) ref << k * 1e-3 << ',' << 0.01 - 0.1 * k * 1e-3 << '\n';
  const Result simx = RunBinary("simulate --model " + model + " --velocity " +
                                Write("xonly.csv", ref.str()) + " --out " + fout);
  ASSERT_EQ(simx.code, 0) << simx.err;
  const std::string f = Slurp(fout);
  const std::size_t row2 = f.find('\n', f.find('\n') + 1) + 1;  // second data row: t,x,xd,...
  std::stringstream cells(f.substr(row2, f.find('\n', row2) - row2));
  std::string t, x, xd;
  std::getline(cells, t, ',');
  std::getline(cells, x, ',');
  std::getline(cells, xd, ',');
  EXPECT_NEAR(std::stod(xd), -0.1, 1e-9);
}

TEST(SkillidCli, RecordErrorsAreOneLineNamingFileColumnAndFix) {
  const std::string out = " --out " + Dir() + "/m.json";
  // A record given as a plain CSV: told to use --record.
  ExpectUsageError(RunBinary("identify --input " + kWallRecord + out),
                   "a haptic_node record (columns t_ns, seq, x, y, z, ...): read it with --record");
  // Its nanosecond column read as seconds: an error naming the file and column, not a scaling.
  ExpectUsageError(RunBinary("identify --input " + kWallRecord +
                             " --time-column t_ns --position-column z --output-column fz" + out),
                   "wall_bounce_record.csv: time column 't_ns' is in ns, not seconds");
  const std::string ns = Write("ns.csv", "t,x,f\n0,0,0\n1000000,1,1\n2000000,2,3\n3000000,3,2\n");
  ExpectUsageError(
      RunBinary("identify --input " + ns + out),
      "ns.csv: time column 't' has a median step of 1e+06 s: it looks like nanoseconds");
  ExpectUsageError(RunBinary("identify" + out), "give either --input FILE");
  ExpectUsageError(RunBinary("identify --input " + ns + " --record " + kWallRecord + out),
                   "give either --input FILE");
  ExpectUsageError(RunBinary("identify --record " + kWallRecord + " --axis w" + out), "--axis");
  const std::string flat = Write("flat.csv",
                                 "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz\n0,1,0,0,1,0,0,0,0,0,0\n"
                                 "1000000,2,0,0,2,0,0,0,0,0,0\n2000000,3,0,0,3,0,0,0,0,0,0\n");
  ExpectUsageError(RunBinary("identify --record " + flat + " --axis x" + out),
                   "flat.csv: column 'x' is constant: the tool did not move along x");
  ExpectUsageError(
      RunBinary("identify --record " + Write("nots.csv", "seq,z,vz,fz\n1,0,0,0\n") + out),
      "a haptic_node record needs a time column 't_ns' [ns] or 't_s' [s]");
  ExpectUsageError(
      RunBinary("report --model " + Write("m.json", "{}") + " --velocity " + kWallRecord),
      "--velocity");
}

// Adding a method is one registry row: skillid offers it, its description and its options,
// validates them and hands their values to it.
TEST(SkillidCli, ARegisteredMethodIsAChoiceWithItsDescriptionAndOptions) {
  namespace id = identification;
  static int seen_iterations = -1;
  id::MethodInfo row{
      "kmeans-test",
      "k-means with its own iteration limit (a test row)",
      {},
      [](const id::Regression& r, const id::IdentifyConfig& c, int s, const id::ProgressFn& p) {
        seen_iterations = c.kmeans.max_iterations;
        return id::IdentifyKMeans(r, c.regression, s, c.kmeans, p);
      }};
  id::OptionValue def;
  def.integer = 300;
  row.options.push_back({"--lloyd-iterations",
                         "Lloyd iterations per start",
                         id::MethodOption::Kind::kPositiveInt,
                         def,
                         true,
                         {},
                         [](const id::OptionValue& v, id::IdentifyConfig* c) {
                           c->kmeans.max_iterations = v.integer;
                         }});
  id::RegisterMethod(row);

  const char* help[] = {"skillid", "identify", "--help"};
  std::ostringstream out, err;
  EXPECT_EQ(RunSkillid(3, help, out, err), 0);
  EXPECT_NE(out.str().find("kmeans-test = k-means with its own iteration limit"), std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("--lloyd-iterations"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("(for kmeans-test)"), std::string::npos) << out.str();

  const std::string in = Write("arx.csv", ArxCsv());
  const std::string model = Dir() + "/m.json";
  const char* run[] = {
      "skillid",  "identify",     "--method",   "kmeans-test", "--lloyd-iterations",
      "7",        "--regressors", "x,1",        "--quiet",     "--input",
      in.c_str(), "--out",        model.c_str()};
  std::ostringstream out2, err2;
  EXPECT_EQ(RunSkillid(13, run, out2, err2), 0) << err2.str();
  EXPECT_EQ(seen_iterations, 7);
  EXPECT_NE(Slurp(model).find("\"format\": \"hvt.skill_model/1\""), std::string::npos);

  run[5] = "0";  // validated as the row says: a positive number
  std::ostringstream out3, err3;
  EXPECT_EQ(RunSkillid(13, run, out3, err3), 2);
  EXPECT_NE(err3.str().find("--lloyd-iterations"), std::string::npos) << err3.str();
}

TEST(SkillidCli, InProcessRunReturnsUsageCodeForMissingRequiredFlag) {
  const char* argv[] = {"skillid", "identify", "--input", "x.csv"};
  std::ostringstream out, err;
  EXPECT_EQ(RunSkillid(4, argv, out, err), 2);
  EXPECT_NE(err.str().find("--out"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace hvt::skillid
