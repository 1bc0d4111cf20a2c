#pragma once
// Confidence intervals for a count of independent events (docs/rates.md):
// the exact two-sided interval of a Poisson mean (Garwood 1936). For k
// events seen, the mean lies in [lo, hi] with confidence c, where
//   lo = Q^-1(k,   (1 - c)/2),   hi = Q^-1(k + 1, (1 + c)/2),
// Q^-1(a, p) the p-quantile of the Gamma(a, 1) distribution (lo = 0 when
// k = 0). A rate r = k / E with a known exposure E has [lo/E, hi/E].

namespace coagflow {

// The regularized lower incomplete gamma function P(a, x) = γ(a, x)/Γ(a),
// a > 0, x ≥ 0: the Gamma(a, 1) distribution function.
double regularized_lower_gamma(double a, double x);

// x with P(a, x) = p, 0 < p < 1.
double gamma_quantile(double a, double p);

struct CountInterval {
  double lo, hi;
};

// The exact interval of a Poisson mean from `count` ≥ 0 events at
// confidence 0 < `confidence` < 1.
CountInterval poisson_interval(double count, double confidence = 0.95);

}  // namespace coagflow
