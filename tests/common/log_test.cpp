#include "common/log/log.hpp"

#include <gtest/gtest.h>

namespace bodybooth::log {
namespace {

TEST(LogTest, LevelsPerCategory) {
  setLogLevels("vision=debug,*=warning");
  EXPECT_TRUE(enabled("Vision", Level::Debug));
  EXPECT_FALSE(enabled("Pipeline", Level::Info));
  EXPECT_TRUE(enabled("Pipeline", Level::Error));
  setLogLevels("*=off");
  EXPECT_FALSE(enabled("Vision", Level::Error) && enabled("Other", Level::Error));
  setLogLevels("*=info,vision=info");
}

TEST(LogTest, BadSpecIsRejectedAndChangesNothing) {
  setLogLevels("*=info");
  EXPECT_THROW(setLogLevels("vision=loud"), std::invalid_argument);
  EXPECT_TRUE(enabled("vision", Level::Info));
}

}  // namespace
}  // namespace bodybooth::log
