#include "drivers/poisson_interval.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace coagflow {

// The series γ(a,x) = e^-x x^a Σ x^n / (a (a+1) … (a+n)) converges fast for
// x < a + 1; above that the continued fraction of the upper function Γ(a,x)
// (evaluated by the modified Lentz method) does.
static double lower_gamma_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

static double upper_gamma_continued_fraction(double a, double x) {
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  return h * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double regularized_lower_gamma(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) throw std::invalid_argument("regularized_lower_gamma: needs a > 0 and x >= 0");
  if (x == 0.0) return 0.0;
  if (x < a + 1.0) return lower_gamma_series(a, x);
  return 1.0 - upper_gamma_continued_fraction(a, x);
}

double gamma_quantile(double a, double p) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("gamma_quantile: needs 0 < p < 1");
  // P(a, ·) rises monotonically from 0 to 1: bracket, then bisect in x to
  // the last bit (a few hundred evaluations at most).
  double lo = 0.0, hi = a + 10.0 * std::sqrt(a) + 10.0;
  while (regularized_lower_gamma(a, hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (regularized_lower_gamma(a, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

CountInterval poisson_interval(double count, double confidence) {
  if (!(count >= 0.0) || !std::isfinite(count)) throw std::invalid_argument("poisson_interval: needs a count >= 0");
  if (!(confidence > 0.0 && confidence < 1.0)) throw std::invalid_argument("poisson_interval: needs 0 < confidence < 1");
  const double tail = 0.5 * (1.0 - confidence);
  const double lo = count > 0.0 ? gamma_quantile(count, tail) : 0.0;
  return {lo, gamma_quantile(count + 1.0, 1.0 - tail)};
}

}  // namespace coagflow
