#include "drivers/cluster_stats.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "kernels/cluster_labels.hpp"

namespace coagflow {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Slope of the least-squares line y = a + D x.
double least_squares_slope(const std::vector<double>& xs, const std::vector<double>& ys) {
  const double n = double(xs.size());
  double mx = 0, my = 0;
  for (size_t k = 0; k < xs.size(); ++k) {
    mx += xs[k];
    my += ys[k];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (size_t k = 0; k < xs.size(); ++k) {
    sxx += (xs[k] - mx) * (xs[k] - mx);
    sxy += (xs[k] - mx) * (ys[k] - my);
  }
  return sxx > 0 ? sxy / sxx : kNaN;
}
}  // namespace

ClusterShape cluster_shape(const double S[6]) {
  Eigen::Matrix3d m;
  m << S[0], S[3], S[4],  //
      S[3], S[1], S[5],   //
      S[4], S[5], S[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m, Eigen::EigenvaluesOnly);
  Eigen::Vector3d l = solver.eigenvalues();  // ascending
  ClusterShape shape{};
  for (int k = 0; k < 3; ++k) shape.principal_radii[k] = std::sqrt(std::max(0.0, l[2 - k]));
  const double trace = l[0] + l[1] + l[2];
  const double spread = (l[0] - l[1]) * (l[0] - l[1]) + (l[1] - l[2]) * (l[1] - l[2]) + (l[2] - l[0]) * (l[2] - l[0]);
  shape.asphericity = trace > 0 ? spread / (2 * trace * trace) : kNaN;
  return shape;
}

ClusterSummary summarise_clusters(const ClusterTable& t) {
  const int nc = t.n_clusters;
  auto size = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t.size);
  auto wall = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t.wall);
  auto perc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t.percolating);
  auto R2 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t.mean_R2);
  auto S = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t.gyration);

  ClusterSummary s;
  s.n_clusters = nc;
  int largest_cluster = -1;
  double z_num = 0, z_den = 0, n_num = 0, n_den = 0, a_num = 0, a_den = 0;
  std::map<int, std::pair<double, int>> log_rg_by_size;  // size -> (sum ln(Rg/R), count)
  for (int c = 0; c < nc; ++c) {
    const int i = size(c);
    if (i >= 2) s.n_p += i;
    if (wall(c)) s.n_w += i;
    if (i > s.largest) {
      s.largest = i;
      largest_cluster = c;
    }
    if (perc(c)) {
      ++s.n_percolating;
      continue;
    }
    const double Rg2 = S(c, 0) + S(c, 1) + S(c, 2);
    z_num += double(i) * i * Rg2;
    z_den += double(i) * i;
    if (i >= 2) {
      n_num += Rg2;
      n_den += 1;
    }
    if (i >= 3) {
      const double Sc[6] = {S(c, 0), S(c, 1), S(c, 2), S(c, 3), S(c, 4), S(c, 5)};
      a_num += i * cluster_shape(Sc).asphericity;
      a_den += i;
      auto& entry = log_rg_by_size[i];
      entry.first += 0.5 * std::log(Rg2 / R2(c));
      entry.second += 1;
    }
  }
  s.Rg_z = z_den > 0 ? std::sqrt(z_num / z_den) : kNaN;
  s.Rg_n = n_den > 0 ? std::sqrt(n_num / n_den) : kNaN;
  s.mean_asphericity = a_den > 0 ? a_num / a_den : kNaN;

  s.size_histogram.assign(s.largest + 1, 0);
  for (int c = 0; c < nc; ++c) ++s.size_histogram[size(c)];

  s.fractal_dimension = kNaN;
  if (log_rg_by_size.size() >= 2) {
    std::vector<double> xs, ys;
    for (const auto& [i, entry] : log_rg_by_size) {
      xs.push_back(entry.first / entry.second);
      ys.push_back(std::log(double(i)));
    }
    s.fractal_dimension = least_squares_slope(xs, ys);
  }

  for (double& r : s.largest_principal_radii) r = kNaN;
  if (largest_cluster >= 0 && !perc(largest_cluster)) {
    const int c = largest_cluster;
    const double Sc[6] = {S(c, 0), S(c, 1), S(c, 2), S(c, 3), S(c, 4), S(c, 5)};
    const ClusterShape shape = cluster_shape(Sc);
    for (int k = 0; k < 3; ++k) s.largest_principal_radii[k] = shape.principal_radii[k];
  }
  return s;
}

ClusterSummary analyse_clusters(const Particles& P, const ContactStore& C, Box box, IntView labels,
                                IntView wall_attached, ClusterTable& table, PosView unwrapped) {
  const int n = P.n;
  if (int(labels.extent(0)) < n || int(wall_attached.extent(0)) < n)
    throw std::invalid_argument("analyse_clusters: labels and wall_attached need P.n entries");
  if (int(C.partner.extent(0)) < n || int(C.wall_contact.extent(0)) < n)
    throw std::invalid_argument("analyse_clusters: contact store smaller than the particle set");
  if (n > 0 && !(box.L > 0)) throw std::invalid_argument("analyse_clusters: box length must be positive");
  ImageView images(Kokkos::ViewAllocateWithoutInitializing("coagflow::cluster_images"), n > 0 ? n : 1);
  label_clusters_with_images(C, n, P.x, box, labels, images);
  table = measure_clusters(P, C, box, labels, images);
  mark_wall_attached(table, n, wall_attached);
  if (unwrapped.extent(0) > 0) {
    if (int(unwrapped.extent(0)) < n) throw std::invalid_argument("analyse_clusters: unwrapped needs P.n rows");
    unwrap_positions(P.x, images, box, n, unwrapped);
  }
  return summarise_clusters(table);
}

ClusterSummary analyse_clusters(const Particles& P, const ContactStore& C, Box box, IntView labels,
                                IntView wall_attached) {
  ClusterTable table;
  return analyse_clusters(P, C, box, labels, wall_attached, table, PosView());
}

}  // namespace coagflow
