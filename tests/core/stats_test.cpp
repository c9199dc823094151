// The Wilson score interval against values computed by hand (and by statsmodels'
// proportion_confint(method="wilson")).
#include <gtest/gtest.h>

#include "t4t/core/stats.h"

namespace t4t {
namespace {

TEST(Proportion, WilsonIntervalKnownValues) {
  const Proportion all{13, 13};
  EXPECT_DOUBLE_EQ(all.rate(), 1.0);
  EXPECT_NEAR(all.lower(), 0.77189, 1e-4);  // 13/13 is not certainty
  EXPECT_DOUBLE_EQ(all.upper(), 1.0);
  const Proportion half{50, 100};
  EXPECT_NEAR(half.lower(), 0.40383, 1e-4);
  EXPECT_NEAR(half.upper(), 0.59617, 1e-4);
  const Proportion none{0, 20};
  EXPECT_DOUBLE_EQ(none.lower(), 0.0);
  EXPECT_NEAR(none.upper(), 0.16113, 1e-4);
  const Proportion p{74, 100};
  EXPECT_LT(p.lower(), p.rate());
  EXPECT_GT(p.upper(), p.rate());
}

TEST(Proportion, EmptyAndText) {
  const Proportion empty;
  EXPECT_DOUBLE_EQ(empty.lower(), 0.0);
  EXPECT_DOUBLE_EQ(empty.upper(), 1.0);
  EXPECT_EQ(empty.text(), "- (n=0)");
  EXPECT_EQ((Proportion{13, 13}.text()), "100.0% [77.2, 100.0] (n=13)");
  Proportion sum{1, 2};
  sum += Proportion{3, 4};
  EXPECT_EQ(sum.k, 4);
  EXPECT_EQ(sum.n, 6);
}

}  // namespace
}  // namespace t4t
