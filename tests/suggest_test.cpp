// The did-you-mean rule (suggest.hpp): nearest within 2 edits, first on a tie, nothing beyond.
#include "geardyn/suggest.hpp"

#include <gtest/gtest.h>

namespace geardyn {
namespace {

TEST(DidYouMean, SuggestsTheNearestName) {
  // simulat → simulate: one insertion; modes is 6 edits away.
  EXPECT_EQ(did_you_mean("simulat", {"modes", "simulate", "sweep"}), " (did you mean 'simulate'?)");
  // mian → main: two substitutions (i↔a); mesh is 3 edits away.
  EXPECT_EQ(did_you_mean("mian", {"mesh", "main"}), " (did you mean 'main'?)");
  // --tend → --t-end: one insertion, --dt two deletions and one substitution.
  EXPECT_EQ(did_you_mean("--tend", {"--dt", "--t-end"}), " (did you mean '--t-end'?)");
}

TEST(DidYouMean, NothingBeyondTwoEdits) {
  EXPECT_EQ(did_you_mean("frobnicate", {"modes", "simulate"}), "");
  EXPECT_EQ(did_you_mean("abc", {"xyz"}), "");  // three substitutions
  EXPECT_EQ(did_you_mean("anything", {}), "");
}

TEST(DidYouMean, NearerWinsAndTheFirstWinsATie) {
  // ab: ax and ay one substitution each (the first listed wins), abcd two insertions.
  EXPECT_EQ(did_you_mean("ab", {"abcd", "ax", "ay"}), " (did you mean 'ax'?)");
  EXPECT_EQ(did_you_mean("ab", {"abcd", "ay", "ax"}), " (did you mean 'ay'?)");
}

}  // namespace
}  // namespace geardyn
