#include "drivers/event_tracker.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <functional>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "drivers/checkpoint.hpp"
#include "drivers/timeseries_writer.hpp"

namespace coagflow {

namespace {

std::string joined(const std::vector<int>& sizes) {
  std::string s;
  for (size_t k = 0; k < sizes.size(); ++k) s += (k ? ";" : "") + std::to_string(sizes[k]);
  return s;
}

std::vector<int> host_copy(const IntView& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return std::vector<int>(h.data(), h.data() + h.extent(0));
}

void to_device(const std::vector<long long>& values, const IntView& v, const std::string& what) {
  if (values.size() != v.extent(0))
    throw std::runtime_error("checkpoint: " + what + " has " + std::to_string(values.size()) + " entries, the run " +
                             std::to_string(v.extent(0)));
  auto h = Kokkos::create_mirror_view(v);
  for (size_t k = 0; k < values.size(); ++k) h(k) = int(values[k]);
  Kokkos::deep_copy(v, h);
}

}  // namespace

EventTracker::EventTracker(int n) : before_(n), now_(n), roots_("coagflow::event_roots", n) {}

void EventTracker::open(const std::string& path, bool resume, long long step) {
  path_ = path;
  if (file_) std::fclose(file_);
  const bool keep = resume && std::filesystem::exists(path);
  if (keep) io::TimeseriesWriter::truncate_after_step(path, step);
  file_ = std::fopen(path.c_str(), keep ? "a" : "w");
  if (!file_) throw std::runtime_error("cannot open '" + path + "': " + std::strerror(errno));
  if (!keep) std::fprintf(file_, "%s\n", header());
  std::fflush(file_);
}

EventTracker::~EventTracker() {
  if (file_) std::fclose(file_);
}

int EventTracker::check(const Particles& P, const ContactStore& C, long long step, double t, double tGphi) {
  if (!file_) throw std::logic_error("EventTracker::check before open");
  identify_clusters(P, C, roots_, now_);
  int events = 0;
  if (have_before_) {
    const ClusterChanges changes = changed_particles(before_, now_);
    if (!changes.id.empty()) {
      const std::vector<int> now_size = host_copy(now_.size), now_wall = host_copy(now_.wall);
      for (const ClusterEvent& e : classify_cluster_changes(changes.before, changes.after,
                                                            {before_size_, before_wall_}, {now_size, now_wall})) {
        std::fprintf(file_, "%lld,%s,%s,%s,%s,%s\n", step, io::TimeseriesWriter::format_value(t).c_str(),
                     io::TimeseriesWriter::format_value(tGphi).c_str(), e.kind.c_str(), joined(e.before).c_str(),
                     joined(e.after).c_str());
        ++events;
      }
      if (events > 0 && std::fflush(file_) != 0)
        throw std::runtime_error("cannot write '" + path_ + "': " + std::strerror(errno));
      before_size_ = now_size;
      before_wall_ = now_wall;
    }
  } else {
    before_size_ = host_copy(now_.size);
    before_wall_ = host_copy(now_.wall);
    events += write_census(step, t, tGphi);
  }
  std::swap(before_, now_);
  have_before_ = true;
  written_ += events;
  return events;
}

// The clusters the first check finds, unless they are all free single
// particles at step 0: the clusters on the wall (any size) and the clusters
// of two or more, so that the events that follow can be replayed from it.
int EventTracker::write_census(long long step, double t, double tGphi) {
  std::vector<int> on_wall, clustered;
  for (std::size_t k = 0; k < before_size_.size(); ++k) {
    if (before_size_[k] == 0) continue;  // not a cluster's name
    if (before_wall_[k]) on_wall.push_back(before_size_[k]);
    if (before_size_[k] > 1) clustered.push_back(before_size_[k]);
  }
  if (step == 0 && on_wall.empty() && clustered.empty()) return 0;
  std::sort(on_wall.begin(), on_wall.end(), std::greater<int>());
  std::sort(clustered.begin(), clustered.end(), std::greater<int>());
  std::fprintf(file_, "%lld,%s,%s,census,%s,%s\n", step, io::TimeseriesWriter::format_value(t).c_str(),
               io::TimeseriesWriter::format_value(tGphi).c_str(), joined(on_wall).c_str(), joined(clustered).c_str());
  if (std::fflush(file_) != 0) throw std::runtime_error("cannot write '" + path_ + "': " + std::strerror(errno));
  return 1;
}

void EventTracker::flush() {
  if (!file_) return;
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0)
    throw std::runtime_error("cannot write '" + path_ + "': " + std::strerror(errno));
}

void EventTracker::save(io::CheckpointData& d) const {
  d.scalars["events/have_before"] = have_before_ ? 1 : 0;
  d.scalars["events/written"] = double(written_);
  auto put = [&](const char* name, const IntView& v) {
    const std::vector<int> h = host_copy(v);
    d.int_arrays[name].assign(h.begin(), h.end());
  };
  put("events/name", before_.name);
  put("events/size", before_.size);
  put("events/wall", before_.wall);
}

void EventTracker::restore(const io::CheckpointData& d) {
  have_before_ = d.scalars.at("events/have_before") != 0;
  written_ = static_cast<long long>(d.scalars.at("events/written"));
  to_device(d.int_arrays.at("events/name"), before_.name, "events/name");
  to_device(d.int_arrays.at("events/size"), before_.size, "events/size");
  to_device(d.int_arrays.at("events/wall"), before_.wall, "events/wall");
  before_size_ = host_copy(before_.size);
  before_wall_ = host_copy(before_.wall);
}

}  // namespace coagflow
