#pragma once
// events.csv: the clusters' aggregation, breakage, erosion, deposition and
// detachment during a run (docs/outputs.md), for population-balance rates.
// Every output.events_check_steps particle steps the clusters are named by
// their members on the device (kernels/cluster_identity.hpp), compared with
// the previous check's, and what changed is classified on the host
// (drivers/cluster_events.hpp) and written one row an event. The previous
// check's tables go into the checkpoint, so a resumed run writes the rows
// the uninterrupted one would have.
#include <cstdio>
#include <string>
#include <vector>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "drivers/cluster_events.hpp"
#include "kernels/cluster_identity.hpp"

namespace coagflow {
namespace io { struct CheckpointData; }

class EventTracker {
 public:
  explicit EventTracker(int n);
  // The events.csv to write to (resume: keep its rows up to `step`).
  void open(const std::string& path, bool resume, long long step);
  ~EventTracker();
  EventTracker(const EventTracker&) = delete;
  EventTracker& operator=(const EventTracker&) = delete;

  // The clusters now; from the second call on, the events since the last
  // (each row is in the file when it returns). The first call writes a
  // `census` row of the clusters it finds, unless they are all free single
  // particles at step 0. Returns the rows written.
  int check(const Particles& P, const ContactStore& C, long long step, double t, double tGphi);
  // Rows in the file made durable (fsync), at checkpoints.
  void flush();
  long long events_written() const { return written_; }

  void save(io::CheckpointData& d) const;
  void restore(const io::CheckpointData& d);

  static const char* header() { return "step,t,tGphi,kind,sizes_before,sizes_after"; }

 private:
  int write_census(long long step, double t, double tGphi);

  std::string path_;
  std::FILE* file_ = nullptr;
  ClusterIdentity before_, now_;
  IntView roots_;
  std::vector<int> before_size_, before_wall_;  // host copies of before_'s tables
  bool have_before_ = false;
  long long written_ = 0;
};

}  // namespace coagflow
