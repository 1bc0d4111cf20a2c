#pragma once
// The positions of the last frame of a run's snapshots.h5 (tests that compare
// runs read them back through the HDF5 C API, as a user's script would).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <string>
#include <vector>

namespace coagflow::testing {

inline std::vector<double> last_snapshot_positions(const std::string& h5) {
  hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  hid_t g = H5Gopen2(f, "/snapshots", H5P_DEFAULT);
  H5G_info_t info;
  H5Gget_info(g, &info);
  char name[64];
  H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, info.nlinks - 1, name, sizeof name, H5P_DEFAULT);
  hid_t d = H5Dopen2(g, (std::string(name) + "/particles/position").c_str(), H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  hsize_t dims[2];
  H5Sget_simple_extent_dims(sp, dims, nullptr);
  std::vector<double> x(dims[0] * dims[1]);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
  H5Sclose(sp);
  H5Dclose(d);
  H5Gclose(g);
  H5Fclose(f);
  return x;
}

}  // namespace coagflow::testing
