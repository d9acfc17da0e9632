#include <gtest/gtest.h>

#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

TEST(Cli, VersionPrints) {
  auto r = runLcpr("version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("lcpr "), std::string::npos) << r.output;
}

TEST(Cli, UnknownSubcommandFails) {
  auto r = runLcpr("no-such-command");
  EXPECT_NE(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace lcpr::test
