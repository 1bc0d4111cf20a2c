#pragma once
// The theory of a Brownian pair of equal spheres under the model's pair
// laws (docs/physics.md §10): Fuchs' stability ratio
//   W = 2R ∫_{2R}^∞ β(r) e^{U(r)/kT} dr / r²,
// which divides Smoluchowski's perikinetic rate 8kT/(3η), and the
// probability that a pair released at centre distance b touches before it
// has drifted apart to q,
//   p(b, q) = ∫_b^q g dr / ∫_{2R}^q g dr,   g = β e^{U/kT} / r²,
// the solution of the radial backward equation that a Brownian dynamics run
// samples directly. U is the pair's DLVO energy and β = D∞ / D_rr(r) the
// relative radial resistance. Host-only set-up code; the energies are the
// kernels' laws (kernels/laws/).
#include <string>

#include "kernels/laws/interaction_params.hpp"

namespace coagflow {

// The hydrodynamic interaction of the pair's relative radial motion.
enum class PairHydrodynamics {
  None,   // β = 1: freely draining spheres (Smoluchowski, Fuchs)
  Model,  // β = 1 + 2 c(h) / (6 π η R): the model's normal pair resistance
          // between two Stokes-dragged spheres (the squeeze in its window,
          // or Honig's tapered to honig_reach; kernels/laws/lubrication.hpp)
  Honig,  // β = (6u² + 13u + 2) / (6u² + 4u), u = h/R: Honig, Roebersen &
          // Wiersema's (1971) fit to the exact two-sphere resistance, untapered
};

// The pair's energy as a function of the surface gap.
enum class PairEnergy {
  Model,     // what the kernels apply: van der Waals at max(h, h0) (so a
             // constant force below h0), the double layer at max(h, 0), both
             // zero beyond the DLVO cut-off gap, shifted to U = 0 there
  Hamaker,   // the textbook energy: unregularised Hamaker van der Waals plus
             // the double layer, zero at infinity (the references' U)
};

struct BrownianPair {
  double radius = 0;      // R, m
  double kT = 0;          // J
  double viscosity = 0;   // Pa s (enters β only through c / (6 π η R))
  PairLawParams law;      // Hamaker constant, double layer, h0, cut-off
  law::LubricationParams lubrication{1e-3, 0.01, 0.5};
  bool lubrication_on = true;  // PairHydrodynamics::Model without lubrication is None
  PairHydrodynamics hydrodynamics = PairHydrodynamics::Model;
  PairEnergy energy_form = PairEnergy::Model;

  double energy(double h) const;            // U(h), J
  double resistance_ratio(double h) const;  // β(h)
  // g(r) of the integrals above, at centre distance r (1/m²).
  double weight(double r) const;
};

// The pair of a scene's nominal spheres at temperature kT (J): its laws as
// make_interaction_params built them, with the chosen hydrodynamics and energy.
BrownianPair brownian_pair(const InteractionParams& ip, double radius, double kT, PairHydrodynamics hydrodynamics,
                           PairEnergy energy = PairEnergy::Model);

// ∫ g dr from centre distance r_from to r_to (r_to may be infinity), 1/m.
double fuchs_integral(const BrownianPair& pair, double r_from, double r_to);

// W: 1 for hard spheres without hydrodynamic interaction.
double stability_ratio(const BrownianPair& pair);

// p(b, q) for 2R <= b <= q; throws std::invalid_argument otherwise.
double contact_probability(const BrownianPair& pair, double b, double q);

// The stability ratio a Brownian dynamics measurement of p at (b, q)
// implies, with the theory's g beyond b: the inner integral ∫_{2R}^b g
// follows from p as ∫_b^q g (1 - p)/p, so
//   W = 2R [∫_b^q g (1 - p)/p + ∫_b^∞ g]
// (Northrup, Allison & McCammon's b-surface method, their free-diffusion
// formula when g = 1/r² beyond b).
double stability_ratio_from_contact_probability(const BrownianPair& pair, double b, double q, double p);

// What the pair resistances, summed over the neighbours of a uniform
// suspension, take from a sphere's short-time self-mobility, to first
// order in the volume fraction: D_s / D0 = 1 - K phi with
//   K = ∫ (r/R)² (β − 1) / (2β) d(r/R)
// (a free neighbour at r takes c/(c_d + 2c) = (β − 1)/(2β) of the mobility
// along the line of centres; a third of it on average over directions).
// The exact many-sphere hydrodynamics give K = 1.83 (Batchelor 1976); the
// pairwise sum of a long-range resistance counts far more (K = 24 for
// Honig's to 8 R): it is sound only where K phi is small. β of
// PairHydrodynamics::Model; 0 without lubrication.
double crowding_coefficient(const BrownianPair& pair);

// A warning ("" if none) for Honig's resistance (lubrication.pair_normal =
// "honig") where K phi > 0.05: the pairwise sum then slows every sphere far
// more than the exact many-sphere hydrodynamics do.
std::string crowding_warning(const InteractionParams& ip, double radius, double volume_fraction);

}  // namespace coagflow
