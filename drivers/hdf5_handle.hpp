#pragma once
// Small owners and helpers over the HDF5 C API, shared by the snapshot and
// checkpoint writers. Every failure becomes a std::runtime_error that names
// what was being done and HDF5's own innermost reason, instead of HDF5
// printing its error stack on stderr.
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace coagflow::io::h5 {

// The most specific message on HDF5's current error stack ("" if none).
inline std::string error_detail() {
  std::string detail;
  auto take_first = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    auto* s = static_cast<std::string*>(out);
    if (n == 0 && e && e->desc) *s = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, take_first, &detail);
  return detail;
}

// Silences HDF5's automatic error printing for a scope (we throw instead).
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

[[noreturn]] inline void fail(const std::string& what) {
  const std::string detail = error_detail();
  throw std::runtime_error("HDF5: cannot " + what + (detail.empty() ? "" : " (" + detail + ")"));
}

inline void check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

// Move-only owner of one HDF5 id (file, group, dataset, dataspace, ...).
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close, const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) fail(what);
  }
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      close_ = o.close_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// File-access properties for coagflow's files.
// - No file locking (HDF5 >= 1.10.7 locks by default): a run must never fail
//   to write a frame because ParaView or h5py has the file open.
// - hold_metadata_until_flush: the metadata cache may not evict (and so
//   write) anything before H5Fflush/H5Fclose. Raw data go to space that no
//   flushed metadata references yet, so until the next flush the file on disk
//   stays exactly as it was at the last one: a kill in between loses only the
//   frame being written. (What HDF5 1.10 cannot give is atomicity of the flush
//   itself; see snapshot_writer.hpp.)
inline Handle file_access(bool hold_metadata_until_flush) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create file-access properties");
#if H5_VERSION_GE(1, 10, 7) && !(H5_VERS_MAJOR == 1 && H5_VERS_MINOR == 12 && H5_VERS_RELEASE == 0)
  check(H5Pset_file_locking(fapl.get(), 0, 1), "switch file locking off");
#endif
  if (hold_metadata_until_flush) {
    H5AC_cache_config_t config;
    config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    check(H5Pget_mdc_config(fapl.get(), &config), "read metadata-cache settings");
    config.incr_mode = H5C_incr__off;
    config.flash_incr_mode = H5C_flash_incr__off;
    config.decr_mode = H5C_decr__off;
    config.evictions_enabled = 0;
    check(H5Pset_mdc_config(fapl.get(), &config), "hold metadata until flush");
  }
  return fapl;
}

inline Handle open_group(hid_t loc, const std::string& name) {
  return Handle(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose, "open group '" + name + "'");
}
inline Handle create_group(hid_t loc, const std::string& name) {
  return Handle(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                "create group '" + name + "'");
}

// True when every component of a relative path exists (H5Lexists alone fails
// on a missing intermediate group).
inline bool exists(hid_t loc, const std::string& path) {
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t slash = path.find('/', start);
    if (slash == std::string::npos) slash = path.size();
    const std::string prefix = path.substr(0, slash);
    if (!prefix.empty() && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    start = slash + 1;
  }
  return true;
}

inline void write_dataset(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type,
                          const std::vector<hsize_t>& dims, const void* data, hid_t dcpl = H5P_DEFAULT) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
               "create dataspace for '" + name + "'");
  Handle set(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
             "create dataset '" + name + "'");
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count > 0)
    check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset '" + name + "'");
}

inline std::vector<hsize_t> dataset_dims(hid_t loc, const std::string& name) {
  Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset '" + name + "'");
  Handle space(H5Dget_space(set.get()), H5Sclose, "get dataspace of '" + name + "'");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("get rank of '" + name + "'");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0) fail("get dims of '" + name + "'");
  return dims;
}

inline std::size_t element_count(const std::vector<hsize_t>& dims) {
  std::size_t n = 1;
  for (hsize_t d : dims) n *= static_cast<std::size_t>(d);
  return n;
}

// Reads a whole dataset, converted to T (HDF5 converts between numeric types).
template <class T>
std::vector<T> read_dataset(hid_t loc, const std::string& name, hid_t mem_type,
                            std::vector<hsize_t>* dims_out = nullptr) {
  const std::vector<hsize_t> dims = dataset_dims(loc, name);
  std::vector<T> values(element_count(dims));
  Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset '" + name + "'");
  if (!values.empty())
    check(H5Dread(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "read dataset '" + name + "' (damaged data or failed checksum)");
  if (dims_out) *dims_out = dims;
  return values;
}

inline void write_attribute(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type, const void* value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar dataspace");
  if (H5Aexists(loc, name.c_str()) > 0) check(H5Adelete(loc, name.c_str()), "replace attribute '" + name + "'");
  Handle attr(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
              "create attribute '" + name + "'");
  check(H5Awrite(attr.get(), mem_type, value), "write attribute '" + name + "'");
}
inline void write_attribute(hid_t loc, const std::string& name, double v) {
  write_attribute(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &v);
}
inline void write_attribute(hid_t loc, const std::string& name, long long v) {
  write_attribute(loc, name, H5T_NATIVE_LLONG, H5T_STD_I64LE, &v);
}
inline void write_attribute(hid_t loc, const std::string& name, int v) {
  write_attribute(loc, name, H5T_NATIVE_INT, H5T_STD_I32LE, &v);
}

template <class T>
T read_attribute(hid_t loc, const std::string& name, hid_t mem_type) {
  if (H5Aexists(loc, name.c_str()) <= 0) throw std::runtime_error("HDF5: attribute '" + name + "' is missing");
  Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute '" + name + "'");
  T value{};
  check(H5Aread(attr.get(), mem_type, &value), "read attribute '" + name + "'");
  return value;
}

// A text stored as a scalar fixed-length string dataset (readable as bytes by
// h5py); `length` records the exact size so an empty text round-trips too.
inline void write_text_dataset(hid_t loc, const std::string& name, const std::string& text) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  check(H5Tset_size(type.get(), text.empty() ? 1 : text.size()), "size string type");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "pad string type");
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar dataspace");
  Handle set(H5Dcreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
             "create dataset '" + name + "'");
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  check(H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()), "write dataset '" + name + "'");
  write_attribute(set.get(), "length", static_cast<long long>(text.size()));
}

inline std::string read_text_dataset(hid_t loc, const std::string& name) {
  Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset '" + name + "'");
  Handle type(H5Dget_type(set.get()), H5Tclose, "get type of '" + name + "'");
  if (H5Tget_class(type.get()) != H5T_STRING) throw std::runtime_error("HDF5: '" + name + "' is not a string");
  const std::size_t size = H5Tget_size(type.get());
  std::string text(size, '\0');
  check(H5Dread(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), "read dataset '" + name + "'");
  const auto length = read_attribute<long long>(set.get(), "length", H5T_NATIVE_LLONG);
  if (length < 0 || static_cast<std::size_t>(length) > size)
    throw std::runtime_error("HDF5: '" + name + "' has an inconsistent length");
  text.resize(static_cast<std::size_t>(length));
  return text;
}

}  // namespace coagflow::io::h5
