// A rate k/n with its 95 % Wilson score interval (docs/campaign.md "Rates"): every run counts in n.
#pragma once

namespace jetsim::campaign {

struct Rate {
  long k = 0, n = 0;
  double p = 0.0;   ///< k / n (0 when n = 0)
  double lo = 0.0;  ///< lower bound of the Wilson interval (0 when n = 0)
  double hi = 1.0;  ///< upper bound (1 when n = 0)
};

/// k successes of n trials with the Wilson score interval at z standard deviations (1.959964: 95 %).
Rate wilson(long k, long n, double z = 1.959963984540054);

}  // namespace jetsim::campaign
