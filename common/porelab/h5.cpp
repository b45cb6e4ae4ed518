#include "porelab/h5.h"

#include <fmt/format.h>

#include <cstring>

namespace porelab::h5 {
namespace {

// Silences HDF5's automatic stack printing (per thread in thread-safe builds, so it is re-applied
// before each file is opened).
void quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// The innermost (first detected) message of the current error stack, or "".
std::string hdf5_reason() {
  std::string reason;
  auto walk = [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
    auto* out = static_cast<std::string*>(data);
    if (n == 0 && e->desc) *out = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason;
}

void check(herr_t status, const std::string& what, const std::string& where) {
  if (status < 0) fail(what, where);
}

Handle make(hid_t id, Handle::Closer c, const std::string& what, const std::string& where) {
  if (id < 0) fail(what, where);
  return Handle(id, c);
}

// Scalar or simple dataspace of the given dims.
Handle space(const std::vector<hsize_t>& dims, const std::string& where) {
  if (dims.empty()) return make(H5Screate(H5S_SCALAR), H5Sclose, "create scalar dataspace for", where);
  return make(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "create dataspace for", where);
}

Handle string_type(const std::string& where) {
  Handle t = make(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type for", where);
  check(H5Tset_size(t.get(), H5T_VARIABLE), "set string size for", where);
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "set string encoding for", where);
  return t;
}

std::string join(const std::string& parent, const std::string& name) {
  if (parent.empty() || parent.back() == '/') return parent + name;
  return parent + "/" + name;
}

}  // namespace

void fail(const std::string& what, const std::string& where) {
  const std::string reason = hdf5_reason();
  if (reason.empty()) throw Error(fmt::format("HDF5: cannot {} '{}'", what, where));
  throw Error(fmt::format("HDF5: cannot {} '{}' ({})", what, where, reason));
}

void Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = H5I_INVALID_HID;
}

// ---- attributes ----------------------------------------------------------------------------

bool Object::has_attribute(const std::string& name) const {
  const htri_t e = H5Aexists(id(), name.c_str());
  if (e < 0) fail("look up attribute", where_ + "@" + name);
  return e > 0;
}

namespace {
// Deletes an existing attribute so that set_attribute can change its type or size.
void drop_attribute(const Object& o, const std::string& name) {
  if (o.has_attribute(name)) check(H5Adelete(o.id(), name.c_str()), "replace attribute", o.where() + "@" + name);
}

void write_attribute(const Object& o, const std::string& name, hid_t type, const std::vector<hsize_t>& dims, const void* data) {
  const std::string at = o.where() + "@" + name;
  drop_attribute(o, name);
  Handle s = space(dims, at);
  Handle a = make(H5Acreate2(o.id(), name.c_str(), type, s.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute", at);
  check(H5Awrite(a.get(), type, data), "write attribute", at);
}

Handle open_attribute(const Object& o, const std::string& name) {
  return make(H5Aopen(o.id(), name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute", o.where() + "@" + name);
}

size_t attribute_size(hid_t a, const std::string& at) {
  Handle s = make(H5Aget_space(a), H5Sclose, "get dataspace of attribute", at);
  const hssize_t n = H5Sget_simple_extent_npoints(s.get());
  if (n < 0) fail("count elements of attribute", at);
  return static_cast<size_t>(n);
}
}  // namespace

void Object::set_attribute(const std::string& name, const std::string& value) {
  const std::string at = where_ + "@" + name;
  Handle t = string_type(at);
  const char* p = value.c_str();
  write_attribute(*this, name, t.get(), {}, &p);
}

void Object::set_attribute(const std::string& name, double value) {
  write_attribute(*this, name, H5T_NATIVE_DOUBLE, {}, &value);
}

void Object::set_attribute(const std::string& name, int64_t value) {
  write_attribute(*this, name, H5T_NATIVE_INT64, {}, &value);
}

void Object::set_attribute(const std::string& name, const std::vector<double>& values) {
  write_attribute(*this, name, H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(values.size())}, values.data());
}

std::string Object::string_attribute(const std::string& name) const {
  const std::string at = where_ + "@" + name;
  Handle a = open_attribute(*this, name);
  Handle ft = make(H5Aget_type(a.get()), H5Tclose, "get type of attribute", at);
  if (H5Tget_class(ft.get()) != H5T_STRING) throw Error(fmt::format("HDF5: attribute '{}' is not a string", at));
  if (attribute_size(a.get(), at) != 1) throw Error(fmt::format("HDF5: attribute '{}' is not a single string", at));
  const htri_t variable = H5Tis_variable_str(ft.get());
  if (variable < 0) fail("inspect string type of attribute", at);
  if (variable) {
    Handle t = string_type(at);
    char* p = nullptr;
    check(H5Aread(a.get(), t.get(), &p), "read attribute", at);
    std::string out = p ? p : "";
    H5free_memory(p);
    return out;
  }
  const size_t n = H5Tget_size(ft.get());
  std::string out(n, '\0');
  Handle t = make(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type for", at);
  check(H5Tset_size(t.get(), n), "set string size for", at);
  check(H5Aread(a.get(), t.get(), out.data()), "read attribute", at);
  out.resize(std::strlen(out.c_str()));
  return out;
}

double Object::double_attribute(const std::string& name) const {
  const std::vector<double> v = doubles_attribute(name);
  if (v.size() != 1) throw Error(fmt::format("HDF5: attribute '{}@{}' holds {} values, expected one", where_, name, v.size()));
  return v[0];
}

int64_t Object::int_attribute(const std::string& name) const {
  const std::string at = where_ + "@" + name;
  Handle a = open_attribute(*this, name);
  if (attribute_size(a.get(), at) != 1) throw Error(fmt::format("HDF5: attribute '{}' is not a single value", at));
  int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), "read attribute", at);
  return v;
}

std::vector<double> Object::doubles_attribute(const std::string& name) const {
  const std::string at = where_ + "@" + name;
  Handle a = open_attribute(*this, name);
  std::vector<double> v(attribute_size(a.get(), at));
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()), "read attribute", at);
  return v;
}

// ---- datasets ------------------------------------------------------------------------------

std::vector<hsize_t> Dataset::dims() const {
  Handle s = make(H5Dget_space(id()), H5Sclose, "get dataspace of", where_);
  const int rank = H5Sget_simple_extent_ndims(s.get());
  if (rank < 0) fail("get rank of", where_);
  std::vector<hsize_t> d(static_cast<size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(s.get(), d.data(), nullptr) < 0) fail("get shape of", where_);
  return d;
}

void Dataset::append_raw(hid_t type, const void* values, size_t n) {
  const std::vector<hsize_t> d = dims();
  if (d.size() != 1) throw Error(fmt::format("HDF5: cannot append to '{}': not a 1-D dataset", where_));
  if (n == 0) return;
  const hsize_t old = d[0], count = n, grown = old + count;
  check(H5Dset_extent(id(), &grown), "extend", where_);
  Handle file_space = make(H5Dget_space(id()), H5Sclose, "get dataspace of", where_);
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &old, nullptr, &count, nullptr), "select rows of", where_);
  Handle mem = space({count}, where_);
  check(H5Dwrite(id(), type, mem.get(), file_space.get(), H5P_DEFAULT, values), "append to", where_);
}

void Dataset::read_raw(hid_t type, void* out, size_t n) const {
  if (n == 0) return;
  check(H5Dread(id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), "read", where_);
}

// ---- groups --------------------------------------------------------------------------------

std::string Group::child(const std::string& name) const { return join(where_, name); }

bool Group::exists(const std::string& name) const {
  // H5Lexists fails (rather than returning false) when an intermediate component is missing.
  std::string prefix;
  size_t from = 0;
  while (from <= name.size()) {
    const size_t slash = name.find('/', from);
    const std::string part = name.substr(from, slash == std::string::npos ? std::string::npos : slash - from);
    if (!part.empty()) {
      prefix = prefix.empty() ? part : prefix + "/" + part;
      const htri_t e = H5Lexists(id(), prefix.c_str(), H5P_DEFAULT);
      if (e < 0) fail("look up", child(prefix));
      if (e == 0) return false;
    }
    if (slash == std::string::npos) break;
    from = slash + 1;
  }
  return !prefix.empty();
}

Group Group::group(const std::string& name) const {
  return Group(make(H5Gopen2(id(), name.c_str(), H5P_DEFAULT), H5Gclose, "open group", child(name)), child(name), file_);
}

Group Group::create_group(const std::string& name) {
  return Group(make(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create group", child(name)),
               child(name), file_);
}

Group Group::require_group(const std::string& name) { return exists(name) ? group(name) : create_group(name); }

void Group::remove(const std::string& name) { check(H5Ldelete(id(), name.c_str(), H5P_DEFAULT), "remove", child(name)); }

std::vector<std::string> Group::children() const {
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  check(H5Literate(id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit, &names), "list the members of", where_);
  return names;
}

Dataset Group::dataset(const std::string& name) const {
  return Dataset(make(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset", child(name)), child(name));
}

Dataset Group::write_raw(const std::string& name, hid_t type, const void* data, const std::vector<hsize_t>& dims) {
  const std::string at = child(name);
  Handle s = space(dims, at);
  Dataset d(make(H5Dcreate2(id(), name.c_str(), type, s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, "create dataset", at), at);
  size_t n = 1;
  for (hsize_t e : dims) n *= static_cast<size_t>(e);
  if (n > 0) check(H5Dwrite(d.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset", at);
  return d;
}

Dataset Group::write(const std::string& name, const std::vector<Vec3>& data) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  return write_raw(name, H5T_NATIVE_DOUBLE, data.data(), {static_cast<hsize_t>(data.size()), 3});
}

Dataset Group::write(const std::string& name, const std::vector<Quat>& data) {
  std::vector<double> q(4 * data.size());
  for (size_t p = 0; p < data.size(); ++p) {
    q[4 * p] = data[p].w();
    q[4 * p + 1] = data[p].x();
    q[4 * p + 2] = data[p].y();
    q[4 * p + 3] = data[p].z();
  }
  return write(name, q, data.size(), 4);
}

std::vector<Vec3> Group::read_vec3(const std::string& name) const {
  std::vector<hsize_t> d;
  const std::vector<double> flat = read<double>(name, &d);
  if (!(d.size() == 2 && d[1] == 3) && !(d.size() == 1 && d[0] == 0))
    throw Error(fmt::format("HDF5: dataset '{}' is not an N x 3 array", child(name)));
  std::vector<Vec3> out(flat.size() / 3);
  for (size_t k = 0; k < out.size(); ++k) out[k] = Vec3(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]);
  return out;
}

Dataset Group::write_strings(const std::string& name, const std::vector<std::string>& values) {
  const std::string at = child(name);
  Handle t = string_type(at);
  Handle s = space({static_cast<hsize_t>(values.size())}, at);
  Dataset d(make(H5Dcreate2(id(), name.c_str(), t.get(), s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, "create dataset", at), at);
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  if (!p.empty()) check(H5Dwrite(d.id(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "write dataset", at);
  return d;
}

std::vector<std::string> Group::read_strings(const std::string& name) const {
  const std::string at = child(name);
  Dataset d = dataset(name);
  const std::vector<hsize_t> dims = d.dims();
  if (dims.size() != 1) throw Error(fmt::format("HDF5: dataset '{}' is not a 1-D list of strings", at));
  Handle ft = make(H5Dget_type(d.id()), H5Tclose, "get type of", at);
  if (H5Tget_class(ft.get()) != H5T_STRING || H5Tis_variable_str(ft.get()) <= 0)
    throw Error(fmt::format("HDF5: dataset '{}' is not a list of variable-length strings", at));
  std::vector<char*> p(dims[0], nullptr);
  Handle t = string_type(at);
  if (!p.empty()) check(H5Dread(d.id(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "read", at);
  std::vector<std::string> out;
  for (char* s : p) {
    out.emplace_back(s ? s : "");
    H5free_memory(s);
  }
  return out;
}

Dataset Group::create_series_raw(const std::string& name, hid_t type, hsize_t chunk) {
  const std::string at = child(name);
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
  Handle s = make(H5Screate_simple(1, &zero, &unlimited), H5Sclose, "create dataspace for", at);
  Handle plist = make(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "create properties for", at);
  const hsize_t c = chunk > 0 ? chunk : 1;
  check(H5Pset_chunk(plist.get(), 1, &c), "set chunking of", at);
  return Dataset(make(H5Dcreate2(id(), name.c_str(), type, s.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT), H5Dclose,
                      "create extendible dataset", at),
                 at);
}

// ---- files ---------------------------------------------------------------------------------

File::File(Handle h, std::filesystem::path p) : Group(std::move(h), p.string() + ":/", p.string()), path_(std::move(p)) {}

File File::create(const std::filesystem::path& path) {
  quiet();
  return File(make(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "create file", path.string()), path);
}

File File::open(const std::filesystem::path& path, Mode mode) {
  quiet();
  const unsigned flags = mode == Mode::read ? H5F_ACC_RDONLY : H5F_ACC_RDWR;
  const char* what = mode == Mode::read ? "open file for reading" : "open file for writing";
  return File(make(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose, what, path.string()), path);
}

void File::flush() { check(H5Fflush(id(), H5F_SCOPE_GLOBAL), "flush", path_.string()); }

}  // namespace porelab::h5
