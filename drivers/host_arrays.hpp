#pragma once
// Views to and from flat host vectors of double, as the run folder's files
// hold them, and rows put into particle-id order.
#include <Kokkos_Core.hpp>
#include <stdexcept>
#include <vector>

namespace coagflow {

template <class View>
std::vector<double> host_vector(const View& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<double> out(h.size());
  for (size_t i = 0; i < h.size(); ++i) out[i] = static_cast<double>(h.data()[i]);
  return out;
}

template <class View>
void set_from_vector(const View& v, const std::vector<double>& src) {
  auto h = Kokkos::create_mirror_view(v);
  if (src.size() != h.size()) throw std::runtime_error("checkpoint array has the wrong size");
  for (size_t i = 0; i < h.size(); ++i) h.data()[i] = static_cast<typename View::value_type>(src[i]);
  Kokkos::deep_copy(v, h);
}

// Per-particle rows (`components` values each) moved from index order to
// particle-id order: out[id(i)] = in[i]. Outputs are written in id order so
// that frames stay comparable whatever order the particles are stored in.
template <class T, class IdMirror>
std::vector<T> in_id_order(const std::vector<T>& in, const IdMirror& id, int components) {
  std::vector<T> out(in.size());
  for (size_t i = 0; i < id.extent(0); ++i)
    for (int c = 0; c < components; ++c) out[components * size_t(id(i)) + c] = in[components * i + c];
  return out;
}

}  // namespace coagflow
