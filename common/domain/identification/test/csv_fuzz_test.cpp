// The CSV fuzz entry point (shared with the libFuzzer target tests/fuzz/identification) on the
// seed corpus plus deterministic random mutations, with the main compiler. A crash, an
// exception other than core::InputError, or a failed invariant fails the test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "hvt/identification/internal/fuzz_entry.hpp"

namespace hvt::identification {
namespace {

std::vector<std::string> Corpus() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(HVT_FUZZ_CORPUS_DIR)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    out.push_back(ss.str());
  }
  return out;
}

int Feed(const std::string& s) {
  return internal::FuzzCsvEntry(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

std::string Mutate(std::string s, std::mt19937_64& rng) {
  static const char* kTokens[] = {",",  "\n",    "\r\n",   "nan", "inf", "-", "+",
                                  "e",  "1e308", "1e-320", "0",   ".",   " ", "\"",
                                  "xd", "t",     "f",      "xdd", "\0"};
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const std::size_t pos = s.empty() ? 0 : rng() % (s.size() + 1);
    switch (rng() % 5) {
      case 0:
        if (!s.empty() && pos < s.size()) s[pos] = static_cast<char>(rng() & 0xff);
        break;
      case 1:
        s.insert(pos, kTokens[rng() % (sizeof(kTokens) / sizeof(kTokens[0]))]);
        break;
      case 2:
        if (pos < s.size()) s.erase(pos, 1 + rng() % 8);
        break;
      case 3: {  // duplicate a line
        const std::size_t a = s.rfind('\n', pos);
        const std::size_t b = s.find('\n', pos);
        if (a != std::string::npos && b != std::string::npos && b > a) {
          s.insert(b, s.substr(a, b - a));
        }
        break;
      }
      default:
        s = s.substr(0, pos);
    }
  }
  return s;
}

TEST(IdentCsvFuzz, CorpusIsHandled) {
  const auto corpus = Corpus();
  ASSERT_GE(corpus.size(), 5u);
  int accepted = 0;
  for (const auto& c : corpus) accepted += Feed(c) == 0;
  EXPECT_GE(accepted, 2) << "some seeds must be valid trials";
}

TEST(IdentCsvFuzz, RandomMutationsNeverCrash) {
  const auto corpus = Corpus();
  std::mt19937_64 rng(20070101);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string s = corpus[static_cast<std::size_t>(i) % corpus.size()];
    const int rounds = 1 + i % 3;
    for (int r = 0; r < rounds; ++r) s = Mutate(s, rng);
    accepted += Feed(s) == 0;
  }
  EXPECT_GT(accepted, 0);
}

TEST(IdentCsvFuzz, EdgeInputsAreRejectedCleanly) {
  EXPECT_EQ(Feed(""), 1);
  EXPECT_EQ(Feed(std::string(1, '\0')), 1);
  EXPECT_EQ(Feed("t,x,f\n"), 1);
  EXPECT_EQ(Feed(std::string(100000, ',')), 1);
  EXPECT_EQ(Feed("t,x,f\n0,0,0\n0,0,0\n0,0,0\n"), 1);  // non-increasing time
}

}  // namespace
}  // namespace hvt::identification
