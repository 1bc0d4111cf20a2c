#include "drivers/checkpoint.hpp"

#include <unistd.h>

#include <algorithm>
#include <set>
#include <stdexcept>

#include "drivers/atomic_file.hpp"
#include "drivers/hdf5_handle.hpp"

namespace coagflow::io {
namespace {

constexpr const char* kFormat = "coagflow-checkpoint";
constexpr int kFormatVersion = 1;

// Array names become HDF5 paths under /real or /int ("particles/x").
void check_name(const std::string& name, const char* kind) {
  auto bad = [&](const std::string& why) {
    throw std::invalid_argument("checkpoint: " + std::string(kind) + " array name '" + name + "' " + why);
  };
  if (name.empty()) bad("is empty");
  if (name.front() == '/' || name.back() == '/') bad("starts or ends with '/'");
  if (name.find("//") != std::string::npos) bad("has an empty component");
  if (name.find('\0') != std::string::npos) bad("holds a NUL character");
  std::size_t start = 0;
  while (start <= name.size()) {
    auto slash = name.find('/', start);
    if (slash == std::string::npos) slash = name.size();
    const std::string part = name.substr(start, slash - start);
    if (part == "." || part == "..") bad("has a '.' or '..' component");
    start = slash + 1;
  }
}

std::vector<hsize_t> shape_of(const CheckpointData& d, const std::string& name, std::size_t size) {
  const auto it = d.shapes.find(name);
  if (it == d.shapes.end()) return {static_cast<hsize_t>(size)};
  const auto& shape = it->second;
  if (shape.empty()) throw std::invalid_argument("checkpoint: array '" + name + "' has an empty shape");
  std::size_t count = 1;
  for (auto s : shape) count *= s;
  if (count != size)
    throw std::invalid_argument("checkpoint: array '" + name + "' has " + std::to_string(size) +
                                " values but its shape holds " + std::to_string(count));
  return std::vector<hsize_t>(shape.begin(), shape.end());
}

// Names in one map may not nest ("a" and "a/b"): one would be a dataset and a group.
template <class Map>
void check_names(const Map& arrays, const char* kind) {
  for (const auto& [name, values] : arrays) {
    check_name(name, kind);
    for (auto slash = name.find('/'); slash != std::string::npos; slash = name.find('/', slash + 1))
      if (arrays.count(name.substr(0, slash)))
        throw std::invalid_argument("checkpoint: " + std::string(kind) + " array '" + name + "' sits inside array '" +
                                    name.substr(0, slash) + "'");
  }
}

void validate(const CheckpointData& d) {
  check_names(d.real_arrays, "real");
  check_names(d.int_arrays, "int");
  for (const auto& [name, values] : d.real_arrays) {
    if (d.int_arrays.count(name))
      throw std::invalid_argument("checkpoint: '" + name + "' is both a real and an int array");
    shape_of(d, name, values.size());
  }
  for (const auto& [name, values] : d.int_arrays) shape_of(d, name, values.size());
  for (const auto& [name, shape] : d.shapes)
    if (!d.real_arrays.count(name) && !d.int_arrays.count(name))
      throw std::invalid_argument("checkpoint: shape given for '" + name + "', which is no array");
  for (const auto& [name, value] : d.scalars)
    if (name.empty() || name.find('\0') != std::string::npos)
      throw std::invalid_argument("checkpoint: scalar name '" + name + "' is empty or holds a NUL");
}

void ensure_parent_groups(hid_t root, const std::string& path) {
  for (auto slash = path.find('/'); slash != std::string::npos; slash = path.find('/', slash + 1)) {
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(root, prefix.c_str(), H5P_DEFAULT) <= 0) h5::create_group(root, prefix);
  }
}

// Whole-array datasets with a Fletcher32 checksum (needs chunks: at most
// ~16 MB each, split along the first axis).
void write_checked_array(hid_t root, const std::string& path, hid_t mem_type, hid_t file_type,
                         const std::vector<hsize_t>& dims, const void* data) {
  ensure_parent_groups(root, path);
  const std::size_t count = h5::element_count(dims);
  if (count == 0) {
    h5::write_dataset(root, path, mem_type, file_type, dims, data);
    return;
  }
  std::vector<hsize_t> chunk = dims;
  const hsize_t row = std::max<hsize_t>(1, count / dims[0]) * 8;
  chunk[0] = std::clamp<hsize_t>((16u << 20) / row, 1, dims[0]);
  h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "create dataset properties");
  h5::check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "chunk '" + path + "'");
  h5::check(H5Pset_fletcher32(dcpl.get()), "add a checksum to '" + path + "'");
  h5::write_dataset(root, path, mem_type, file_type, dims, data, dcpl.get());
}

void write_string_attribute(hid_t loc, const std::string& name, const std::string& value) {
  h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  h5::check(H5Tset_size(type.get(), value.size()), "size string type");
  h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar dataspace");
  h5::Handle attr(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                  "create attribute '" + name + "'");
  h5::check(H5Awrite(attr.get(), type.get(), value.data()), "write attribute '" + name + "'");
}

std::string read_string_attribute(hid_t loc, const std::string& name) {
  if (H5Aexists(loc, name.c_str()) <= 0) return "";
  h5::Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute '" + name + "'");
  h5::Handle type(H5Aget_type(attr.get()), H5Tclose, "get type of attribute '" + name + "'");
  if (H5Tget_class(type.get()) != H5T_STRING) return "";
  std::string value(H5Tget_size(type.get()), '\0');
  h5::check(H5Aread(attr.get(), type.get(), value.data()), "read attribute '" + name + "'");
  value.erase(std::find(value.begin(), value.end(), '\0'), value.end());
  return value;
}

void write_file(const std::string& file_path, const CheckpointData& d) {
  h5::QuietErrors quiet;
  auto fapl = h5::file_access(false);
  h5::Handle file(H5Fcreate(file_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                  "create checkpoint '" + file_path + "'");
  const hid_t root = file.get();
  write_string_attribute(root, "format", kFormat);
  h5::write_attribute(root, "format_version", kFormatVersion);
  h5::write_attribute(root, "step", d.step);
  h5::write_attribute(root, "time", d.time);
  h5::write_text_dataset(root, "scene_toml", d.scene_toml);

  // Scalars: names as fixed-width strings, values in the same order.
  h5::create_group(root, "scalars");
  std::size_t width = 1;
  for (const auto& [name, value] : d.scalars) width = std::max(width, name.size());
  std::string names(width * d.scalars.size(), '\0');
  std::vector<double> values;
  std::size_t k = 0;
  for (const auto& [name, value] : d.scalars) {
    std::copy(name.begin(), name.end(), names.begin() + static_cast<std::ptrdiff_t>(k++ * width));
    values.push_back(value);
  }
  h5::Handle name_type(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  h5::check(H5Tset_size(name_type.get(), width), "size string type");
  h5::check(H5Tset_strpad(name_type.get(), H5T_STR_NULLPAD), "pad string type");
  const std::vector<hsize_t> n_scalars{static_cast<hsize_t>(d.scalars.size())};
  h5::write_dataset(root, "scalars/names", name_type.get(), name_type.get(), n_scalars, names.data());
  h5::write_dataset(root, "scalars/values", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, n_scalars, values.data());

  h5::create_group(root, "real");
  h5::create_group(root, "int");
  for (const auto& [name, v] : d.real_arrays)
    write_checked_array(root, "real/" + name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, shape_of(d, name, v.size()), v.data());
  for (const auto& [name, v] : d.int_arrays)
    write_checked_array(root, "int/" + name, H5T_NATIVE_LLONG, H5T_STD_I64LE, shape_of(d, name, v.size()), v.data());
  h5::check(H5Fflush(root, H5F_SCOPE_GLOBAL), "flush checkpoint '" + file_path + "'");
}

// Every dataset below `group`, by its path relative to the group.
std::vector<std::string> datasets_below(hid_t file, const std::string& group) {
  h5::Handle g = h5::open_group(file, group);
  std::vector<std::string> found;
  struct Visit {
    std::vector<std::string>* found;
  } visit{&found};
  auto on_link = [](hid_t loc, const char* name, const H5L_info_t*, void* data) -> herr_t {
    const hid_t obj = H5Oopen(loc, name, H5P_DEFAULT);
    if (obj < 0) return -1;
    if (H5Iget_type(obj) == H5I_DATASET) static_cast<Visit*>(data)->found->push_back(name);
    H5Oclose(obj);
    return 0;
  };
  h5::check(H5Lvisit(g.get(), H5_INDEX_NAME, H5_ITER_INC, on_link, &visit), "list the arrays in '" + group + "'");
  return found;
}

CheckpointData read_file(hid_t root) {
  CheckpointData d;
  const int version = h5::read_attribute<int>(root, "format_version", H5T_NATIVE_INT);
  if (version != kFormatVersion)
    throw std::runtime_error("its format version is " + std::to_string(version) + ", this coagflow reads " +
                             std::to_string(kFormatVersion));
  d.step = h5::read_attribute<long long>(root, "step", H5T_NATIVE_LLONG);
  d.time = h5::read_attribute<double>(root, "time", H5T_NATIVE_DOUBLE);
  d.scene_toml = h5::read_text_dataset(root, "scene_toml");

  {
    h5::Handle set(H5Dopen2(root, "scalars/names", H5P_DEFAULT), H5Dclose, "open 'scalars/names'");
    h5::Handle type(H5Dget_type(set.get()), H5Tclose, "get type of 'scalars/names'");
    const std::size_t width = H5Tget_size(type.get());
    const auto dims = h5::dataset_dims(root, "scalars/names");
    const std::size_t n = h5::element_count(dims);
    std::string names(width * n, '\0');
    if (n)
      h5::check(H5Dread(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, names.data()), "read 'scalars/names'");
    const auto values = h5::read_dataset<double>(root, "scalars/values", H5T_NATIVE_DOUBLE);
    if (values.size() != n) throw std::runtime_error("scalars/names and scalars/values differ in length");
    for (std::size_t i = 0; i < n; ++i) {
      std::string name = names.substr(i * width, width);
      name.erase(std::find(name.begin(), name.end(), '\0'), name.end());
      d.scalars[name] = values[i];
    }
  }

  auto shape_list = [](const std::vector<hsize_t>& dims) { return std::vector<std::size_t>(dims.begin(), dims.end()); };
  for (const auto& name : datasets_below(root, "real")) {
    std::vector<hsize_t> dims;
    d.real_arrays[name] = h5::read_dataset<double>(root, "real/" + name, H5T_NATIVE_DOUBLE, &dims);
    d.shapes[name] = shape_list(dims);
  }
  for (const auto& name : datasets_below(root, "int")) {
    std::vector<hsize_t> dims;
    d.int_arrays[name] = h5::read_dataset<long long>(root, "int/" + name, H5T_NATIVE_LLONG, &dims);
    d.shapes[name] = shape_list(dims);
  }
  return d;
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointData& d,
                      const std::function<void(const std::string&)>& before_rename) {
  validate(d);
  replace_file_atomically(
      path, path + ".tmp", [&](const std::string& tmp) { write_file(tmp, d); }, before_rename);
}

CheckpointData read_checkpoint(const std::string& path) {
  if (::access(path.c_str(), R_OK) != 0)
    throw std::runtime_error("checkpoint '" + path + "' does not exist or cannot be read");
  h5::QuietErrors quiet;
  auto fapl = h5::file_access(false);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (id < 0)
    throw std::runtime_error("checkpoint '" + path +
                             "' is not a readable HDF5 file (truncated or damaged?): " + h5::error_detail());
  h5::Handle file(id, H5Fclose, "open checkpoint");
  if (read_string_attribute(file.get(), "format") != kFormat)
    throw std::runtime_error("'" + path + "' is an HDF5 file but not a coagflow checkpoint (no format=\"" +
                             std::string(kFormat) + "\" attribute)");
  try {
    return read_file(file.get());
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path + "' is damaged or incomplete: " + e.what());
  }
}

}  // namespace coagflow::io
