// jsonNestingDepth: arrays and objects count, brackets inside strings (escaped quotes too) do not.
#include <gtest/gtest.h>

#include <string>

#include "jetsim/common/json_depth.hpp"

using jetsim::jsonNestingDepth;

TEST(JsonDepth, CountsArraysAndObjects) {
  EXPECT_EQ(jsonNestingDepth("1"), 0u);
  EXPECT_EQ(jsonNestingDepth("{}"), 1u);
  EXPECT_EQ(jsonNestingDepth(R"({"a": [1, {"b": []}], "c": [[2]]})"), 4u);
  EXPECT_EQ(jsonNestingDepth("[[]][[[]]]"), 3u);
}

TEST(JsonDepth, BracketsInStringsAreText) {
  EXPECT_EQ(jsonNestingDepth(R"({"[[[": "{{{"})"), 1u);
  EXPECT_EQ(jsonNestingDepth(R"(["a\"[[", "\\", [1]])"), 2u);
}

TEST(JsonDepth, StopsCountingPastTheLimit) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(jsonNestingDepth(deep, 10), 11u);
  EXPECT_EQ(jsonNestingDepth(deep, 200000), 100000u);
  // unbalanced text is measured all the same; the parser rejects it
  EXPECT_EQ(jsonNestingDepth("]]]][["), 2u);
}
