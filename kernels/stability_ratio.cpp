#include "kernels/stability_ratio.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/laws/dlvo_join.hpp"
#include "kernels/laws/drag.hpp"

namespace coagflow {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Energies of the laws in double, whatever Real is.
double pair_vdw_energy(double h, double R, double A) { return double(law::vdw_pp_energy(Real(h), Real(R), Real(R), Real(A))); }
double pair_vdw_force(double h, double R, double A) { return double(law::vdw_pp_force(Real(h), Real(R), Real(R), Real(A))); }
double pair_edl_energy(double h, double R, law::DoubleLayerParams dl) {
  return double(law::edl_energy(Real(h), law::reduced_radius(Real(R), Real(R)), dl));
}

// The kernels' pair energy before the shift to zero at the cut-off: van der
// Waals continued below h0 with its force there (the kernels hold the force
// constant), the double layer at max(h, 0).
double capped_energy(const BrownianPair& p, double h) {
  double U = 0;
  if (p.law.hamaker > 0) {
    const double hc = p.law.h0;
    U += h >= hc ? pair_vdw_energy(h, p.radius, p.law.hamaker)
                 : pair_vdw_energy(hc, p.radius, p.law.hamaker) + pair_vdw_force(hc, p.radius, p.law.hamaker) * (hc - h);
  }
  if (p.law.double_layer_on) U += pair_edl_energy(std::max(h, 0.0), p.radius, p.law.double_layer);
  return U;
}

// 10-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr double kNodes[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244, 0.8650633666889845,
                              0.9739065285171717};
constexpr double kWeights[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820, 0.1494513491505806,
                                0.0666713443086881};

template <class F>
double gauss_legendre(F f, double lo, double hi) {
  const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  double sum = 0;
  for (int k = 0; k < 5; ++k) sum += kWeights[k] * (f(mid - half * kNodes[k]) + f(mid + half * kNodes[k]));
  return sum * half;
}

// ∫ f over [lo, hi], 0 < lo < hi, on geometrically growing panels (64 a
// decade): the integrands vary on the scale of the gap itself.
template <class F>
double log_panels(F f, double lo, double hi) {
  const int n = std::max(8, int(std::ceil(64 * std::log10(hi / lo))));
  const double ratio = std::pow(hi / lo, 1.0 / n);
  double sum = 0, a = lo;
  for (int i = 1; i <= n; ++i) {
    const double b = i == n ? hi : a * ratio;
    sum += gauss_legendre(f, a, b);
    a = b;
  }
  return sum;
}

}  // namespace

double BrownianPair::energy(double h) const {
  if (energy_form == PairEnergy::Hamaker) {
    double U = law.hamaker > 0 ? pair_vdw_energy(h, radius, law.hamaker) : 0.0;
    if (law.double_layer_on) U += pair_edl_energy(h, radius, law.double_layer);
    return U;
  }
  const double cut = law.dlvo_cutoff_gap;
  if (!(h < cut)) return 0.0;  // the kernels apply no DLVO there
  return capped_energy(*this, h) - capped_energy(*this, cut);
}

double BrownianPair::resistance_ratio(double h) const {
  switch (hydrodynamics) {
    case PairHydrodynamics::None:
      return 1.0;
    case PairHydrodynamics::Model: {
      if (!lubrication_on) return 1.0;
      const double c = double(law::lub_normal_pair_coefficient(Real(h), Real(radius), Real(radius), lubrication));
      return 1.0 + 2.0 * c / double(law::stokes_drag_coefficient(Real(viscosity), Real(radius)));
    }
    case PairHydrodynamics::Honig:  // unclamped and untapered: the reference
      return 1.0 + double(law::honig_beta_minus_one(Real(h / radius)));
  }
  return 1.0;
}

double BrownianPair::weight(double r) const {
  const double h = r - 2 * radius;
  // e^{U/kT} capped below overflow: W saturates near 1e300.
  return resistance_ratio(h) * std::exp(std::min(energy(h) / kT, 690.0)) / (r * r);
}

BrownianPair brownian_pair(const InteractionParams& ip, double radius, double kT, PairHydrodynamics hydrodynamics,
                           PairEnergy energy) {
  if (!(radius > 0) || !(kT > 0)) throw std::invalid_argument("brownian_pair: radius and kT must be > 0");
  // Honig's resistance diverges as 1/h at contact: only the unregularised
  // van der Waals energy (-> -infinity there) makes W finite with it.
  if (hydrodynamics == PairHydrodynamics::Honig && energy != PairEnergy::Hamaker)
    throw std::invalid_argument("brownian_pair: Honig's hydrodynamics need the Hamaker energy (W diverges otherwise)");
  if (energy == PairEnergy::Hamaker && !(ip.pair.hamaker > 0))
    throw std::invalid_argument("brownian_pair: the Hamaker energy needs a Hamaker constant > 0");
  BrownianPair p;
  p.radius = radius;
  p.kT = kT;
  p.viscosity = ip.viscosity;
  p.law = ip.pair;
  p.lubrication = ip.lub;
  p.lubrication_on = ip.lubrication;
  p.hydrodynamics = hydrodynamics;
  p.energy_form = energy;
  return p;
}

double fuchs_integral(const BrownianPair& pair, double r_from, double r_to) {
  const double R = pair.radius;
  if (!(r_from >= 2 * R) || !(r_to >= r_from))
    throw std::invalid_argument("fuchs_integral: needs 2R <= r_from <= r_to");
  if (r_to == r_from) return 0.0;
  auto g = [&](double h) { return pair.weight(2 * R + h); };
  // Where the integrand has kinks or ends: the van der Waals cap, the
  // lubrication clamp and window, the DLVO cut-off, the double layer's
  // decay. Beyond `far` g is 1/r² to the precision that matters (exactly
  // so for the model's laws, which end at finite gaps).
  const double lubrication_reach = double(law::lub_normal_pair_reach(Real(R), Real(R), pair.lubrication));
  std::vector<double> breaks = {pair.law.h0, pair.lubrication.eps_in * R, lubrication_reach, 0.5 * lubrication_reach};
  if (pair.law.double_layer_on) {
    const double debye = 1.0 / double(pair.law.double_layer.kappa);
    for (double m : {1.0, 4.0, 16.0, 64.0}) breaks.push_back(m * debye);
  }
  const bool finite_range = pair.energy_form == PairEnergy::Model &&
                            pair.hydrodynamics != PairHydrodynamics::Honig;
  const double far = finite_range ? std::max({double(pair.law.dlvo_cutoff_gap), lubrication_reach, 1e-3 * R})
                                  : 1e4 * R;
  breaks.push_back(far);
  const double h_from = r_from - 2 * R, h_to = std::min(r_to - 2 * R, far);
  std::vector<double> edges;
  for (double b : breaks)
    if (b > h_from && b < h_to) edges.push_back(b);
  std::sort(edges.begin(), edges.end());
  edges.insert(edges.begin(), h_from);
  edges.push_back(h_to);
  double sum = 0;
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    double lo = edges[k];
    const double hi = edges[k + 1];
    if (!(hi > lo)) continue;
    if (lo == 0) {
      // From contact: geometric panels down to 1e-12 of the first edge, and
      // the bounded remainder below by one midpoint.
      lo = 1e-12 * hi;
      sum += g(0.5 * lo) * lo;
    }
    sum += log_panels(g, lo, hi);
  }
  if (r_to - 2 * R > far) {
    // The free tail ∫ dr/r² from max(r_from, 2R + far) to r_to.
    const double r_far = std::max(r_from, 2 * R + far);
    sum += 1.0 / r_far - (r_to == kInfinity ? 0.0 : 1.0 / r_to);
  }
  return sum;
}

double stability_ratio(const BrownianPair& pair) {
  return 2 * pair.radius * fuchs_integral(pair, 2 * pair.radius, kInfinity);
}

double contact_probability(const BrownianPair& pair, double b, double q) {
  const double contact = 2 * pair.radius;
  if (!(b >= contact) || !(q > b))
    throw std::invalid_argument("contact_probability: needs 2R <= b < q, got b = " + std::to_string(b) +
                                " m, q = " + std::to_string(q) + " m");
  const double outer = fuchs_integral(pair, b, q);
  return outer / (fuchs_integral(pair, contact, b) + outer);
}

double stability_ratio_from_contact_probability(const BrownianPair& pair, double b, double q, double p) {
  if (!(p > 0) || !(p <= 1))
    throw std::invalid_argument("stability_ratio_from_contact_probability: p must be in (0, 1]");
  return 2 * pair.radius * (fuchs_integral(pair, b, q) * (1 - p) / p + fuchs_integral(pair, b, kInfinity));
}

double crowding_coefficient(const BrownianPair& pair) {
  if (!pair.lubrication_on) return 0.0;
  BrownianPair model = pair;
  model.hydrodynamics = PairHydrodynamics::Model;
  const double R = pair.radius;
  const double reach = double(law::lub_normal_pair_reach(Real(R), Real(R), pair.lubrication));
  // In the gap u = h/R: (2 + u)² (β − 1)/(2β), flat below the clamp.
  auto f = [&](double u) {
    const double beta = model.resistance_ratio(u * R);
    return (2 + u) * (2 + u) * (beta - 1) / (2 * beta);
  };
  // The clamped gaps (one value), then panels split where a taper starts.
  const double u_in = pair.lubrication.eps_in, u_mid = 0.5 * reach / R, u_reach = reach / R;
  return f(u_in) * u_in + log_panels(f, u_in, u_mid) + log_panels(f, u_mid, u_reach);
}

std::string crowding_warning(const InteractionParams& ip, double radius, double volume_fraction) {
  if (!ip.lubrication || !(ip.lub.honig_reach > 0)) return "";
  const double K = crowding_coefficient(brownian_pair(ip, radius, 1.0, PairHydrodynamics::Model));
  if (!(K * volume_fraction > 0.05)) return "";
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "warning: lubrication.pair_normal = \"honig\" adds Honig's far-field resistance pair by pair (to "
                "lubrication.honig_reach = %.3g R): at phi = %.3g the neighbours take %.0f %% of each sphere's "
                "short-time self-mobility (K phi, K = %.3g), where the exact many-sphere hydrodynamics take %.1f %% "
                "(1.83 phi); it is sound below phi = %.2g (K phi = 0.05): lower phi or honig_reach, or use "
                "\"jeffrey-onishi\" (docs/physics.md §5)",
                double(ip.lub.honig_reach), volume_fraction, 100 * K * volume_fraction, K, 183 * volume_fraction,
                0.05 / K);
  return buf;
}

}  // namespace coagflow
