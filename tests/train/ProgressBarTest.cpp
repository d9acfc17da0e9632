// The training progress bar in a log (no terminal): one line per drawn state, the final state
// exactly once.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "train/ProgressBar.hpp"

namespace lcpr {
namespace {

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(ProgressBar, InALogTheFinalStateIsWrittenOnce) {
  std::ostringstream out;
  ProgressBar bar(out, false, "epoch 1/2", 3, "step", 0, 1e9);
  bar.update(1, "loss 0.5");
  bar.update(2, "loss 0.4");  // within the interval: not drawn
  bar.update(3, "loss 0.3");  // the last: drawn
  bar.finish("loss 0.3");     // the same state: not again
  EXPECT_EQ(lines(out.str()), 2) << out.str();
  EXPECT_NE(out.str().find("epoch 1/2 3/3 loss 0.3"), std::string::npos) << out.str();
}

TEST(ProgressBar, FinishDrawsAStateNotYetShown) {
  std::ostringstream out;
  ProgressBar bar(out, false, "cache", 4, "frame", 0, 1e9);
  bar.update(1, "");
  bar.finish("done");
  EXPECT_EQ(lines(out.str()), 2) << out.str();
  EXPECT_NE(out.str().find("cache 4/4 done"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace lcpr
