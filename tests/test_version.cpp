#include <gtest/gtest.h>

#include <string>

#include "lunarsite/lunarsite.hpp"

TEST(Version, MatchesGeneratedHeader) {
  const std::string v = lunarsite::version();
  EXPECT_EQ(v, std::to_string(lunarsite::kVersionMajor) + "." + std::to_string(lunarsite::kVersionMinor) +
                   "." + std::to_string(lunarsite::kVersionPatch));
}
