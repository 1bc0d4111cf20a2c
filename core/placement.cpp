#include "core/placement.hpp"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <algorithm>

namespace coagflow {
namespace {

// Uniform grid over the box used to find near particles in O(1).
struct HostCellHash {
  double L, cell;
  int nc;
  std::unordered_map<long long, std::vector<int>> cells;
  HostCellHash(double L_, double cell_) : L(L_) {
    // At most 2^20 cells a side: the cells live in a hash map, but their
    // keys must fit a long long.
    nc = std::max(1, static_cast<int>(std::min(std::floor(L_ / cell_), double(1 << 20))));
    cell = L_ / nc;
  }
  int coord(double p) const { return std::min(nc - 1, std::max(0, static_cast<int>(p / cell))); }
  long long key(int i, int j, int k) const { return (static_cast<long long>(i) * nc + j) * nc + k; }
  void insert(int id, const double* p) { cells[key(coord(p[0]), coord(p[1]), coord(p[2]))].push_back(id); }
  template <class F>
  void for_near(const double* p, F&& f) const {
    const int ci = coord(p[0]), cj = coord(p[1]), ck = coord(p[2]);
    // With fewer than 3 cells a side the +-1 stencil would repeat cells: scan them all once.
    const int x0 = nc >= 3 ? ci - 1 : 0, x1 = nc >= 3 ? ci + 1 : nc - 1;
    const int z0 = nc >= 3 ? ck - 1 : 0, z1 = nc >= 3 ? ck + 1 : nc - 1;
    for (int a = x0; a <= x1; ++a)
      for (int j = std::max(0, cj - 1); j <= std::min(nc - 1, cj + 1); ++j)
        for (int b = z0; b <= z1; ++b) {
          auto it = cells.find(key((a % nc + nc) % nc, j, (b % nc + nc) % nc));
          if (it == cells.end()) continue;
          for (int id : it->second) f(id);
        }
  }
};

double min_image(double d, double L) { return d - L * std::round(d / L); }

}  // namespace

HostConfiguration random_placement(const PlacementRequest& req) {
  HostConfiguration c;
  c.x.resize(3 * static_cast<size_t>(req.n));
  c.v.assign(3 * static_cast<size_t>(req.n), 0.0);
  c.radius.resize(req.n);
  std::mt19937_64 rng(req.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double rmax = req.radius;
  if (req.radius_spread > 0) {
    const double s2 = std::log(1.0 + req.radius_spread * req.radius_spread);
    std::normal_distribution<double> gauss(std::log(req.radius) - 0.5 * s2, std::sqrt(s2));
    for (auto& r : c.radius) {
      r = std::clamp(gauss(rng), std::log(0.5 * req.radius), std::log(2.0 * req.radius));
      r = std::exp(r);
      rmax = std::max(rmax, r);
    }
  } else {
    std::fill(c.radius.begin(), c.radius.end(), req.radius);
  }
  HostCellHash hash(req.L, 2.0 * rmax + req.min_gap);
  const long long max_tries = 2000LL * req.n + 100000;
  long long tries = 0;
  for (int i = 0; i < req.n; ++i) {
    const double Ri = c.radius[i];
    const double ylo = Ri + req.min_gap, yhi = req.L - Ri - req.min_gap;
    if (yhi <= ylo)
      throw std::invalid_argument("the box (L = " + std::to_string(req.L) + " m) has no room for a particle of radius " +
                                  std::to_string(Ri) + " m between the walls with scene.min_gap = " +
                                  std::to_string(req.min_gap) + " m: lower scene.min_gap or raise the box");
    for (;;) {
      if (++tries > max_tries)
        throw std::invalid_argument("random placement failed after " + std::to_string(max_tries) + " tries with " +
                                 std::to_string(i) + " of " + std::to_string(req.n) +
                                 " particles placed: lower scene.volume_fraction or scene.min_gap");
      double* p = &c.x[3 * static_cast<size_t>(i)];
      p[0] = uni(rng) * req.L;
      p[1] = ylo + uni(rng) * (yhi - ylo);
      p[2] = uni(rng) * req.L;
      bool ok = true;
      hash.for_near(p, [&](int j) {
        if (!ok) return;
        const double* q = &c.x[3 * static_cast<size_t>(j)];
        const double dx = min_image(q[0] - p[0], req.L), dy = q[1] - p[1], dz = min_image(q[2] - p[2], req.L);
        const double need = Ri + c.radius[j] + req.min_gap;
        if (dx * dx + dy * dy + dz * dz < need * need) ok = false;
      });
      if (ok) {
        hash.insert(i, p);
        break;
      }
    }
  }
  return c;
}

std::string validate_configuration(const HostConfiguration& c, double L, double max_overlap) {
  const int n = c.size();
  double rmax = 0;
  for (double r : c.radius) rmax = std::max(rmax, r);
  for (int i = 0; i < n; ++i) {
    const double* p = &c.x[3 * static_cast<size_t>(i)];
    const double R = c.radius[i], tol = max_overlap * R;
    if (!(p[0] >= 0 && p[0] < L && p[2] >= 0 && p[2] < L))
      return "particle " + std::to_string(i) + " lies outside the periodic box [0, L) in x or z";
    if (!(p[1] >= R - tol && p[1] <= L - R + tol))
      return "particle " + std::to_string(i) + " crosses a wall (y = " + std::to_string(p[1]) + " m)";
  }
  HostCellHash hash(L, 2.0 * rmax * 1.01);
  for (int i = 0; i < n; ++i) hash.insert(i, &c.x[3 * static_cast<size_t>(i)]);
  for (int i = 0; i < n; ++i) {
    const double* p = &c.x[3 * static_cast<size_t>(i)];
    std::string err;
    hash.for_near(p, [&](int j) {
      if (j <= i || !err.empty()) return;
      const double* q = &c.x[3 * static_cast<size_t>(j)];
      const double dx = min_image(q[0] - p[0], L), dy = q[1] - p[1], dz = min_image(q[2] - p[2], L);
      const double overlap = c.radius[i] + c.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (overlap > max_overlap * std::min(c.radius[i], c.radius[j]))
        err = "particles " + std::to_string(i) + " and " + std::to_string(j) + " overlap by " +
              std::to_string(overlap / std::min(c.radius[i], c.radius[j])) + " R (more than " +
              std::to_string(max_overlap) + " R allowed)";
    });
    if (!err.empty()) return err;
  }
  return "";
}

}  // namespace coagflow
