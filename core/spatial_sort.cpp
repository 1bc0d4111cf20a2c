#include "core/spatial_sort.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace coagflow {
namespace {

// The 10 low bits of v spread to every third bit (bit b goes to bit 3b).
KOKKOS_INLINE_FUNCTION unsigned spread_bits_by_3(unsigned v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

KOKKOS_INLINE_FUNCTION int cell_of(Real p, Real width, int cells) {
  const int c = static_cast<int>(p / width);
  return c < 0 ? 0 : (c >= cells ? cells - 1 : c);
}

int bits_for(unsigned long long largest_value) {
  int b = 0;
  while (b < 64 && (largest_value >> b) != 0) ++b;
  return b;
}

}  // namespace

SortGrid make_sort_grid(Box box, Real cell_size) {
  if (!(box.L > 0)) throw std::invalid_argument("spatial sort: the box must have L > 0");
  SortGrid g;
  const double per_axis = cell_size > 0 ? std::floor(double(box.L) / double(cell_size)) : 1.0;
  g.cells = static_cast<int>(std::min<double>(kMaxSortCellsPerAxis, std::max(1.0, per_axis)));
  g.width = box.L / g.cells;
  return g;
}

KeyView spatial_cell_keys(const Particles& P, Box box, Real cell_size, CellOrder order) {
  const SortGrid g = make_sort_grid(box, cell_size);
  KeyView keys(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_keys"), P.n);
  auto x = P.x;
  const int nc = g.cells;
  const Real w = g.width;
  const bool morton = order == CellOrder::Morton;
  Kokkos::parallel_for(
      "coagflow::sort_keys", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        // x and z are in [0, L) after every drift; y may touch the walls.
        const unsigned cx = cell_of(x(i, 0), w, nc), cy = cell_of(x(i, 1), w, nc), cz = cell_of(x(i, 2), w, nc);
        keys(i) = morton ? (spread_bits_by_3(cx) << 2) | (spread_bits_by_3(cy) << 1) | spread_bits_by_3(cz)
                         : (cx * unsigned(nc) + cy) * unsigned(nc) + cz;
      });
  return keys;
}

// Stable least-significant-bit-first radix sort, one bit per pass: a scan
// counts the zeros before each element, zeros keep their order at the front
// and ones theirs at the back. Stable and free of atomics, so the result is
// unique (ties keep the current order) on every backend and thread count.
// ~3 log2(cells) passes of two light kernels: a few ms at N = 1e5, against
// ~100 ms per step, every few hundred steps.
IntView spatial_sort_permutation(const Particles& P, Box box, Real cell_size, CellOrder order) {
  const int n = P.n;
  KeyView keys = spatial_cell_keys(P, box, cell_size, order);
  IntView perm("coagflow::sort_new_to_old", n);
  Kokkos::parallel_for(
      "coagflow::sort_identity", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) { perm(i) = i; });
  if (n <= 1) return perm;

  const SortGrid g = make_sort_grid(box, cell_size);
  const int axis_bits = bits_for(static_cast<unsigned long long>(g.cells - 1));
  const int nbits = order == CellOrder::Morton
                        ? 3 * axis_bits
                        : bits_for(static_cast<unsigned long long>(g.cells) * g.cells * g.cells - 1);

  KeyView keys_out(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_keys_out"), n);
  IntView perm_out(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_perm_out"), n);
  IntView zeros_before(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_zeros_before"), n);
  IntView total_zeros("coagflow::sort_total_zeros", 1);
  for (int bit = 0; bit < nbits; ++bit) {
    auto kin = keys, kout = keys_out;
    auto pin = perm, pout = perm_out;
    auto zb = zeros_before, tz = total_zeros;
    Kokkos::parallel_scan(
        "coagflow::sort_count_zeros", Kokkos::RangePolicy<ExecSpace>(0, n),
        KOKKOS_LAMBDA(int i, int& zeros, bool final) {
          const int is_zero = ((kin(i) >> bit) & 1u) == 0 ? 1 : 0;
          if (final) {
            zb(i) = zeros;
            if (i == n - 1) tz(0) = zeros + is_zero;
          }
          zeros += is_zero;
        });
    Kokkos::parallel_for(
        "coagflow::sort_scatter", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
          const bool one = ((kin(i) >> bit) & 1u) != 0;
          const int dest = one ? tz(0) + (i - zb(i)) : zb(i);
          kout(dest) = kin(i);
          pout(dest) = pin(i);
        });
    std::swap(keys, keys_out);
    std::swap(perm, perm_out);
  }
  return perm;
}

IntView inverse_permutation(const IntView& new_to_old) {
  const int n = static_cast<int>(new_to_old.extent(0));
  IntView old_to_new(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_old_to_new"), n);
  auto p = new_to_old;
  Kokkos::parallel_for(
      "coagflow::sort_inverse", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) { old_to_new(p(k)) = k; });
  return old_to_new;
}

void apply_permutation(Particles& P, ContactStore& C, const IntView& new_to_old) {
  const int n = P.n;
  if (static_cast<int>(new_to_old.extent(0)) != n || C.n != n)
    throw std::invalid_argument("apply_permutation: " + std::to_string(new_to_old.extent(0)) + " entries for " +
                                std::to_string(n) + " particles and " + std::to_string(C.n) + " contact rows");
  permute_rows(P.x, new_to_old);
  for (const VecView& v : {P.v, P.omega, P.force, P.torque}) permute_rows(v, new_to_old);
  for (const RealView& v : {P.radius, P.mass, P.inertia}) permute_rows(v, new_to_old);
  permute_rows(P.id, new_to_old);

  // Contact rows: move row o to row k, remap each partner, and turn the
  // springs to the new canonical orientation (pair_history_sign). Slots keep
  // their positions; only the partner value is looked up (ContactStore::find).
  // The histories are ~7 kMaxContacts values per particle but nearly all
  // slots are free in a dilute suspension, so only the active slots move,
  // through a compact buffer (a full copy of the tables cost ~2.5 steps at
  // N = 1e5). Free slots hold zeros before and after, as reset_slot leaves them.
  // A reordering can make the higher index of a pair the lower one, whose
  // slot must then hold the history: both slots hold it first.
  mirror_contact_histories(C);
  const IntView old_to_new = inverse_permutation(new_to_old);
  auto p = new_to_old;
  auto q = old_to_new;
  const ContactStore cs = C;
  IntView first_active(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_first_active"), n);
  int active = 0;
  Kokkos::parallel_scan(
      "coagflow::sort_count_contacts", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int k, int& sum, bool final) {
        if (final) first_active(k) = sum;
        for (int s = 0; s < kMaxContacts; ++s) sum += cs.partner(p(k), s) >= 0 ? 1 : 0;
      },
      active);
  constexpr int kValues = 7;  // slide (3), roll (3), twist, turned to the new orientation
  Real2View moved(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_history"), active, kValues);
  Int2View partner(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::sort_partner"), n, kMaxContacts);
  Kokkos::parallel_for(
      "coagflow::sort_gather_contacts", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
        const int o = p(k);
        int a = first_active(k);
        for (int s = 0; s < kMaxContacts; ++s) {
          const int j = cs.partner(o, s);
          partner(k, s) = j >= 0 ? q(j) : -1;
          if (j < 0) continue;
          const Real sign = pair_history_sign(o, j, k, q(j));
          for (int c = 0; c < 3; ++c) {
            moved(a, c) = sign * cs.slide(o, s, c);
            moved(a, 3 + c) = sign * cs.roll(o, s, c);
          }
          moved(a, 6) = cs.twist(o, s);
          ++a;
        }
      });
  // Clear the slots that were active in the old layout, then fill the new ones.
  Kokkos::parallel_for(
      "coagflow::sort_clear_contacts", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        for (int s = 0; s < kMaxContacts; ++s)
          if (cs.partner(i, s) >= 0) cs.reset_slot(i, s, -1);
      });
  Kokkos::deep_copy(C.partner, partner);
  Kokkos::parallel_for(
      "coagflow::sort_scatter_contacts", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
        int a = first_active(k);
        for (int s = 0; s < kMaxContacts; ++s) {
          if (cs.partner(k, s) < 0) continue;
          for (int c = 0; c < 3; ++c) {
            cs.slide(k, s, c) = moved(a, c);
            cs.roll(k, s, c) = moved(a, 3 + c);
          }
          cs.twist(k, s) = moved(a, 6);
          ++a;
        }
      });
  permute_rows(C.wall_contact, new_to_old);
  for (const VecView& v : {C.wall_slide, C.wall_roll}) permute_rows(v, new_to_old);
  permute_rows(C.wall_twist, new_to_old);
  // The records (written back by the mirror above) index the old order.
  discard_contact_records(C);
}

}  // namespace coagflow
