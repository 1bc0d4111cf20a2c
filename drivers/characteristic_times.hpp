#pragma once
// The paper's characteristic times (docs/physics.md §7): t_c(n_crit), the
// first time n_p >= n_crit, and t_f(n_crit), the first time n_w >= n_crit,
// for n_crit = N/100 and N/3. The run checks the counts every
// output.crossing_check_steps particle steps and at every time-series row
// (kernels/cluster_counts.hpp), so a time is resolved to that many steps,
// not to the output interval. Kept in the checkpoint.
namespace coagflow {

struct CharacteristicTimes {
  double t_c_third = -1, t_c_hundredth = -1, t_f_third = -1, t_f_hundredth = -1;  // s; -1 = not reached

  bool n_p_pending() const { return t_c_third < 0 || t_c_hundredth < 0; }
  bool n_w_pending() const { return t_f_third < 0 || t_f_hundredth < 0; }

  // A count of n_p (n_w) among N particles at time t.
  void record_n_p(double t, int N, int n_p) {
    record(t_c_third, t, n_p, N / 3.0);
    record(t_c_hundredth, t, n_p, N / 100.0);
  }
  void record_n_w(double t, int N, int n_w) {
    record(t_f_third, t, n_w, N / 3.0);
    record(t_f_hundredth, t, n_w, N / 100.0);
  }

 private:
  static void record(double& slot, double t, int count, double n_crit) {
    if (slot < 0 && count >= n_crit) slot = t;
  }
};

}  // namespace coagflow
