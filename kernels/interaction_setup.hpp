#pragma once
// Turns a scene into the scalar parameters the force kernels take: moduli,
// the DLVO-to-JKR join gap h0, cut-offs, and the reach of all pair laws.
#include "core/scene/scene.hpp"
#include "kernels/laws/interaction_params.hpp"

namespace coagflow {

// box: the box edge L (m); mean_radius: the radius h0 and the cut-offs are
// solved for (docs/physics.md: "solve once per pair type at set-up"; for a
// polydisperse scene the mean pair stands for all pairs [choice]).
// Throws std::invalid_argument naming the keys when the van der Waals to JKR
// join has no gap h0 (values far outside any colloid's).
InteractionParams make_interaction_params(const Scene& s, double box, double mean_radius);

// Throws std::invalid_argument, naming the key that sets the pair laws'
// reach, when the neighbour list (2 Rp + that reach + time.skin Rp) would
// reach beyond half the box, where minimum images stop being unique.
void check_neighbour_reach(const Scene& s, const InteractionParams& ip);

}  // namespace coagflow
