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


// While the stream fits, the sample is the stream: the quantiles are the sorted values' (the median
// the upper middle one); beyond it memory stays bounded, count, mean and maximum stay exact, and the
// kept values are a uniform sample (every 2^k-th), so the quantiles of a shuffled ramp stay close.
TEST(BoundedSample, ExactWhileItFitsBoundedAfter) {
  BoundedSample small(8);
  for (double x : {5.0, 1.0, 4.0, 2.0}) small.add(x);
  EXPECT_EQ(small.count(), 4u);
  EXPECT_DOUBLE_EQ(small.mean(), 3.0);
  EXPECT_DOUBLE_EQ(small.max(), 5.0);
  EXPECT_DOUBLE_EQ(small.last(), 2.0);
  EXPECT_DOUBLE_EQ(small.quantile(0.5), 4.0);  // sorted 1 2 4 5: index 2
  EXPECT_DOUBLE_EQ(small.quantile(0.95), 5.0);
  EXPECT_DOUBLE_EQ(small.quantile(0.0), 1.0);
  EXPECT_EQ(BoundedSample().quantile(0.5), 0.0);

  BoundedSample big(1000);
  const size_t n = 1000003;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>((i * 7919) % n);  // a permutation of 0..n-1
    sum += x;
    big.add(x);
  }
  EXPECT_EQ(big.count(), n);
  EXPECT_LT(big.kept().size(), 1000u);
  EXPECT_GE(big.kept().size(), 400u);
  EXPECT_NEAR(big.mean(), sum / n, 1e-6 * n);
  EXPECT_DOUBLE_EQ(big.max(), static_cast<double>(n - 1));
  EXPECT_NEAR(big.quantile(0.5), 0.5 * n, 0.05 * n);
  EXPECT_NEAR(big.quantile(0.95), 0.95 * n, 0.05 * n);
}

}  // namespace
}  // namespace t4t
