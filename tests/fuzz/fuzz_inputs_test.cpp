// The fuzz entry points (fuzz_entries.hpp, shared with the libFuzzer targets) on their seed
// corpora plus a few thousand deterministic mutations each, with the main compiler: a crash,
// an exception other than core::InputError, or a failed HVT_DEMAND fails the test.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "fuzz_entries.hpp"
#include "mutate.hpp"

namespace hvt::fuzz {
namespace {

const std::string kData = HVT_FUZZ_SOURCE_DIR;

const std::vector<std::string> kJsonTokens = {"{",
                                              "}",
                                              "[",
                                              "]",
                                              ",",
                                              ":",
                                              "\"",
                                              "null",
                                              "true",
                                              "false",
                                              "0",
                                              "-1",
                                              "1e400",
                                              "-1e400",
                                              "1e308",
                                              "1e-320",
                                              "nan",
                                              "NaN",
                                              "-0.0",
                                              "2147483648",
                                              "18446744073709551616",
                                              "\"\"",
                                              "[]",
                                              "{}",
                                              "\\u0000",
                                              "\"user\":",
                                              "\"axis_W\":",
                                              "\"k_Npm\":",
                                              "\"states\":",
                                              "\"theta\":",
                                              "\"regressors\":",
                                              "\"switch_to\":",
                                              "\"segments\":",
                                              "[1e300,1e300,1e300]",
                                              "[0,0,0]",
                                              "[0,0]",
                                              "1e9",
                                              "1e-9"};

TEST(SceneConfigFuzz, EverySeedOfEveryScene) {
  const auto corpus = ReadCorpus(kData + "/scenes/testdata");
  ASSERT_GE(corpus.size(), 10u);
  const MutationStats st = RunCorpusAndMutations(FuzzSceneConfig, corpus, {}, 0, 1);
  EXPECT_GE(st.seeds_accepted, 7) << "every scene's default config must build";
}

TEST(SceneConfigFuzz, MutatedConfigsBuildOrThrowInputError) {
  const auto corpus = ReadCorpus(kData + "/scenes/testdata");
  const MutationStats st =
      RunCorpusAndMutations(FuzzSceneConfig, corpus, kJsonTokens, 20000, 20071);
  EXPECT_GT(st.accepted, 100);
  EXPECT_GT(st.rejected, 100);
}

TEST(SceneConfigFuzz, NumberOverflowIsAnInputError) {
  // Was nlohmann::json::out_of_range escaping LoadSceneConfigFile (exit 1, library text).
  const std::string s = std::string(1, '\0') + "{\"lambda\": 1e400}";
  EXPECT_EQ(Feed(FuzzSceneConfig, s), 1);
}

TEST(ModelJsonFuzz, MutatedModelsLoadOrThrowInputError) {
  const auto corpus = ReadCorpus(kData + "/identification/testdata");
  ASSERT_GE(corpus.size(), 3u);
  const MutationStats st = RunCorpusAndMutations(FuzzModelJson, corpus, kJsonTokens, 20000, 20072);
  EXPECT_GE(st.seeds_accepted, 3);
  EXPECT_GT(st.accepted, 20);
}

TEST(MeshFuzz, MutatedMeshesLoadOrThrowInputError) {
  const auto corpus = ReadCorpus(kData + "/collision/testdata");
  ASSERT_GE(corpus.size(), 5u);
  const std::vector<std::string> tokens = {"facet normal 0 0 1\n",
                                           "outer loop\n",
                                           "vertex 0 0 0\n",
                                           "vertex 1e400 0 0\n",
                                           "vertex nan 0 0\n",
                                           "endloop\n",
                                           "endfacet\n",
                                           "v 0 0 0\n",
                                           "v 1e308 1e308 1e308\n",
                                           "f 1 2 3\n",
                                           "f 1 2 99999\n",
                                           "f -1 -2 -3\n",
                                           "element vertex 4294967295\n",
                                           "element face 3\n",
                                           "end_header\n",
                                           "3 0 1 2\n",
                                           std::string("\xff\xff\xff\x7f", 4),
                                           std::string("\0\0\0\0", 4),
                                           "solid ",
                                           "endsolid"};
  const MutationStats st = RunCorpusAndMutations(FuzzMeshFile, corpus, tokens, 1000, 20073);
  EXPECT_GE(st.seeds_accepted, 4);
  EXPECT_GT(st.accepted, 10);
}

TEST(DdsSampleFuzz, GarbageSamplesAreRejectedOrRenderedSafely) {
  const auto corpus = ReadCorpus(kData + "/dds/testdata");
  ASSERT_GE(corpus.size(), 2u);
  const MutationStats st = RunCorpusAndMutations(FuzzDdsSample, corpus, {}, 3000, 20074);
  EXPECT_GE(st.seeds_accepted, 1) << "the sane seed must be accepted";
  EXPECT_GT(st.accepted, 30);
  EXPECT_GT(st.rejected, 300);
}

TEST(DdsSampleFuzz, RandomBytesOfEveryLength) {
  std::mt19937_64 rng(20075);
  for (int i = 0; i < 500; ++i) {
    std::string s(rng() % 600, '\0');
    for (char& ch : s) ch = static_cast<char>(rng() & 0xff);
    Feed(FuzzDdsSample, s);
  }
}

const std::vector<std::string> kWebTokens = {"%ff",
                                             "%c3%28",
                                             "%00",
                                             "\xff",
                                             "\xc3\x28",
                                             "\xed\xa0\x80",
                                             std::string("\0", 1),
                                             "\r\n",
                                             "\r\n\r\n",
                                             "?token=fuzztoken",
                                             "&token=",
                                             "X-Token: fuzztoken\r\n",
                                             "Origin: http://evil.example\r\n",
                                             "Content-Length: 99999999\r\n",
                                             "Transfer-Encoding: chunked\r\n",
                                             "../",
                                             "/api/state",
                                             "/api/command",
                                             "/ws",
                                             "/js/chart.js/",
                                             "/feedback/",
                                             " HTTP/1.1",
                                             "POST ",
                                             "DELETE ",
                                             "\"",
                                             "<",
                                             "\\"};

TEST(WebRequestFuzz, HostileRequestsAreAnsweredAndTheConsoleLives) {
  const auto corpus = ReadCorpus(kData + "/web/testdata/request");
  ASSERT_GE(corpus.size(), 10u);
  const MutationStats st = RunCorpusAndMutations(FuzzWebRequest, corpus, kWebTokens, 1500, 20076);
  EXPECT_GE(st.seeds_accepted, 2) << "the state request and a command are answered 2xx";
  EXPECT_GT(st.rejected, 100);
}

TEST(WebDdsStringsFuzz, AnyBytesInADdsNameKeepTheJsonValid) {
  const auto corpus = ReadCorpus(kData + "/web/testdata/dds");
  ASSERT_GE(corpus.size(), 4u);
  const MutationStats st =
      RunCorpusAndMutations(FuzzWebDdsStrings, corpus, kWebTokens, 5000, 20077);
  EXPECT_GE(st.seeds_accepted, 1) << "a valid user name is shown as it is";
  EXPECT_GT(st.rejected, 100);
  std::mt19937_64 rng(20078);
  for (int i = 0; i < 2000; ++i) {
    std::string s(rng() % 300, '\0');
    for (char& ch : s) ch = static_cast<char>(rng() & 0xff);
    Feed(FuzzWebDdsStrings, s);
  }
}

}  // namespace
}  // namespace hvt::fuzz
