// The strategy table (strategy.hpp StrategyInfo): wire codes, what comes from a row, and the
// README's generated table.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::training {
namespace {

// The wire contract (HapticStateMsg::strategy, recorded files): each name keeps its code.
TEST(Registry, EveryStrategyKeepsItsWireCode) {
  const std::pair<const char*, int> pinned[] = {
      {"control", 0},   {"enhanced", 1},     {"hvo", 2},          {"fd1", 3},
      {"fd2", 4},       {"fvl", 5},          {"hvo_model", 6},    {"fd_model", 7},
      {"fvl_model", 8}, {"hvo_adaptive", 9}, {"fvl_adaptive", 10}};
  ASSERT_EQ(Strategies().size(), std::size(pinned));
  StrategyRunner runner;
  for (const auto& [name, code] : pinned) {
    const StrategyInfo* row = FindStrategy(name);
    ASSERT_NE(row, nullptr) << name;
    EXPECT_EQ(row->wire_code, code) << name;
    EXPECT_EQ(StrategyByWireCode(code), row) << name;
    EXPECT_EQ(StrategyNames()[static_cast<std::size_t>(code)], name);
    EXPECT_EQ(runner.IndexOf(name), code) << name;
  }
  EXPECT_EQ(StrategyByWireCode(-1), nullptr);
  EXPECT_EQ(StrategyByWireCode(11), nullptr);
  EXPECT_EQ(StrategyByWireCode(255), nullptr);
  EXPECT_EQ(FindStrategy("fvl-model"), nullptr);  // the study's group spelling, not a strategy
}

TEST(Registry, AStrategyIsItsRow) {
  std::set<std::string> groups;
  for (const StrategyInfo& row : Strategies()) {
    auto s = MakeStrategy(row.name);
    ASSERT_TRUE(s) << row.name;
    EXPECT_EQ(&s->info(), &row) << row.name;
    EXPECT_STREQ(s->Name(), row.name);
    EXPECT_EQ(s->NeedsPeer(), row.needs_peer) << row.name;
    EXPECT_EQ(ShowsTrainerAvatar(std::string_view(row.name)), row.shows_trainer_avatar);
    EXPECT_EQ(ShowsTrainerAvatar(static_cast<int>(row.wire_code)), row.shows_trainer_avatar);
    EXPECT_TRUE(groups.insert(row.study_group).second) << row.study_group << " twice";
    EXPECT_GT(std::string(row.description).size(), 10u) << row.name;
    EXPECT_NE(StrategyHelp().find(row.description), std::string::npos) << row.name;
    // Every parameter a row names is a StrategyParams field with a default.
    std::istringstream words(row.params);
    for (std::string w; words >> w;)
      EXPECT_NO_THROW((void)ParameterDefault(w)) << row.name << ": " << w;
  }
  EXPECT_FALSE(ShowsTrainerAvatar(std::string_view("nope")));
  EXPECT_FALSE(ShowsTrainerAvatar(99));
}

TEST(Registry, ParameterDefaultsAreStrategyParamsDefaults) {
  EXPECT_DOUBLE_EQ(ParameterDefault("f0_N"), StrategyParams{}.f0_N);
  EXPECT_DOUBLE_EQ(ParameterDefault("gamma2_mps_per_N"), StrategyParams{}.gamma2_mps_per_N);
  EXPECT_DOUBLE_EQ(ParameterDefault("visual"), 1.0);
  EXPECT_DOUBLE_EQ(ParameterDefault("haptic"), 0.0);
  EXPECT_THROW((void)ParameterDefault("gamma"), core::InputError);
}

TEST(Registry, CueTableHoldsEveryCodeOnceWithItsPhrase) {
  const std::pair<uint32_t, const char*> pinned[] = {{1, "apply larger force"},
                                                     {2, "apply less force"},
                                                     {3, "apply much larger force"},
                                                     {4, "apply much less force"},
                                                     {5, "correct, keep it"}};
  ASSERT_EQ(Cues().size(), std::size(pinned));
  for (std::size_t i = 0; i < Cues().size(); ++i) {
    EXPECT_EQ(Cues()[i].code, pinned[i].first);
    EXPECT_STREQ(CueText(pinned[i].first), pinned[i].second);
    EXPECT_STREQ(Cues()[i].text, pinned[i].second);
  }
  EXPECT_STREQ(CueText(kCueNone), "");
  EXPECT_STREQ(CueText(6), "");
}

// The README's strategy table is StrategyTableMarkdown(), between its markers.
TEST(Registry, ReadmeTableIsGeneratedFromTheTable) {
  std::ifstream f(HVT_TRAINING_README);
  ASSERT_TRUE(f) << HVT_TRAINING_README;
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::string begin = "<!-- StrategyTableMarkdown: begin (generated; do not edit) -->\n";
  const std::string end = "<!-- StrategyTableMarkdown: end -->";
  const auto b = text.find(begin);
  const auto e = text.find(end);
  ASSERT_NE(b, std::string::npos) << "README lacks: " << begin;
  ASSERT_NE(e, std::string::npos) << "README lacks: " << end;
  ASSERT_LT(b, e);
  const std::string table = text.substr(b + begin.size(), e - b - begin.size());
  EXPECT_EQ(table, StrategyTableMarkdown())
      << "common/protocols/training/README.md: replace the table between the markers by:\n"
      << StrategyTableMarkdown();
}

}  // namespace
}  // namespace hvt::training
