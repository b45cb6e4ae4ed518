#include "porelab/h5.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <functional>

#include "porelab/sha256.h"

namespace porelab::h5 {
namespace {

// A file whose close failed (a full disk: the last metadata cannot be flushed) stays open inside
// libhdf5 1.10, and the library's atexit clean-up then crashes closing it again (H5F__close_cb).
// The clean-up is therefore not installed (before any other HDF5 call, at load time); every file
// is closed by its owner (File), and the operating system releases what a failed close leaves.
[[maybe_unused]] const bool kNoAtexitCleanup = [] { return H5dont_atexit() >= 0; }();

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

// Fixed-length strings of `size` bytes, NUL-padded: variable-length strings live in the global
// heap, whose reader trusts the file (a damaged one crashes libhdf5), so none are written or read.
Handle string_type(size_t size, const std::string& where) {
  Handle t = make(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type for", where);
  check(H5Tset_size(t.get(), std::max<size_t>(size, 1)), "set string size for", where);
  check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), "set string padding for", where);
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "set string encoding for", where);
  return t;
}

// The stored string type of an attribute or dataset, refused when it is variable-length.
size_t fixed_string_size(hid_t file_type, const std::string& where) {
  if (H5Tget_class(file_type) != H5T_STRING) throw Error(fmt::format("HDF5: '{}' is not a string", where));
  const htri_t variable = H5Tis_variable_str(file_type);
  if (variable < 0) fail("inspect string type of", where);
  if (variable)
    throw Error(fmt::format("HDF5: '{}' holds variable-length strings, which porelab does not read from files (they cannot be checked); "
                            "rewrite the file with fixed-length strings",
                            where));
  const size_t n = H5Tget_size(file_type);
  if (n == 0 || n > kMaxStringBytes) throw Error(fmt::format("HDF5: '{}': string size {} is out of range", where, n));
  return n;
}

// Guards every read against a size taken from a damaged file.
void check_read_size(double bytes, const std::string& where) {
  if (!(bytes <= static_cast<double>(kMaxReadBytes)))
    throw Error(fmt::format("HDF5: '{}' would be {:.3g} bytes, more than porelab reads from one dataset ({} GiB)", where, bytes,
                            kMaxReadBytes >> 30));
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
  Handle t = string_type(value.size(), at);
  std::string buffer = value;
  buffer.resize(std::max<size_t>(value.size(), 1), '\0');
  write_attribute(*this, name, t.get(), {}, buffer.data());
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
  const size_t n = fixed_string_size(ft.get(), at);
  if (attribute_size(a.get(), at) != 1) throw Error(fmt::format("HDF5: attribute '{}' is not a single string", at));
  std::string out(n, '\0');
  Handle t = string_type(n, at);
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
  const size_t n = attribute_size(a.get(), at);
  check_read_size(8.0 * static_cast<double>(n), at);
  std::vector<double> v(n);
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

size_t Dataset::elements_to_read(size_t element_size) const {
  double n = 1.0;
  for (hsize_t e : dims()) n *= static_cast<double>(e);
  check_read_size(n * static_cast<double>(element_size), where_);
  return static_cast<size_t>(n);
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
  size_t size = 1;
  for (const auto& v : values) size = std::max(size, v.size());
  Handle t = string_type(size, at);
  Handle s = space({static_cast<hsize_t>(values.size())}, at);
  Dataset d(make(H5Dcreate2(id(), name.c_str(), t.get(), s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, "create dataset", at), at);
  std::string buffer(size * values.size(), '\0');
  for (size_t k = 0; k < values.size(); ++k) buffer.replace(k * size, values[k].size(), values[k]);
  if (!values.empty()) check(H5Dwrite(d.id(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "write dataset", at);
  return d;
}

std::vector<std::string> Group::read_strings(const std::string& name) const {
  const std::string at = child(name);
  Dataset d = dataset(name);
  const std::vector<hsize_t> dims = d.dims();
  if (dims.size() != 1) throw Error(fmt::format("HDF5: dataset '{}' is not a 1-D list of strings", at));
  Handle ft = make(H5Dget_type(d.id()), H5Tclose, "get type of", at);
  const size_t size = fixed_string_size(ft.get(), at);
  check_read_size(static_cast<double>(size) * static_cast<double>(dims[0]), at);
  std::string buffer(size * dims[0], '\0');
  Handle t = string_type(size, at);
  if (dims[0] > 0) check(H5Dread(d.id(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "read", at);
  std::vector<std::string> out;
  for (size_t k = 0; k < dims[0]; ++k) {
    const char* s = buffer.data() + k * size;
    out.emplace_back(s, strnlen(s, size));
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

// ---- content checksums ---------------------------------------------------------------------

namespace {

const char* kSealAttribute = "content_sha256";

// The bytes of an attribute or dataset in its native memory type, hashed with its name, type
// class, element size and shape.
void hash_values(Sha256& h, const std::string& kind, const std::string& name, hid_t file_type, hid_t space_id, const std::string& at,
                 const std::function<herr_t(hid_t, void*)>& read) {
  Handle mem = make(H5Tget_native_type(file_type, H5T_DIR_ASCEND), H5Tclose, "get memory type of", at);
  const H5T_class_t cls = H5Tget_class(file_type);
  if (cls == H5T_STRING) fixed_string_size(file_type, at);  // refuses variable-length strings
  const size_t size = H5Tget_size(mem.get());
  const int rank = H5Sget_simple_extent_ndims(space_id);
  if (rank < 0) fail("get rank of", at);
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space_id, dims.data(), nullptr) < 0) fail("get shape of", at);
  double n = 1.0;
  for (hsize_t d : dims) n *= static_cast<double>(d);
  check_read_size(n * static_cast<double>(size), at);
  std::string bytes(static_cast<size_t>(n) * size, '\0');
  if (!bytes.empty()) check(read(mem.get(), bytes.data()), "read", at);
  std::string head = fmt::format("{}\n{}\n{}\n{}\n{}\n", kind, name, static_cast<int>(cls), size, rank);
  for (hsize_t d : dims) head += std::to_string(d) + "\n";
  h.update(head);
  h.update(bytes);
}

void hash_attributes(Sha256& h, hid_t obj, const std::string& where) {
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t idx = 0;
  check(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, visit, &names), "list the attributes of", where);
  for (const auto& n : names) {
    if (n == kSealAttribute) continue;
    const std::string at = where + "@" + n;
    Handle a = make(H5Aopen(obj, n.c_str(), H5P_DEFAULT), H5Aclose, "open attribute", at);
    Handle t = make(H5Aget_type(a.get()), H5Tclose, "get type of attribute", at);
    Handle s = make(H5Aget_space(a.get()), H5Sclose, "get dataspace of attribute", at);
    hash_values(h, "attribute", n, t.get(), s.get(), at, [&](hid_t mem, void* out) { return H5Aread(a.get(), mem, out); });
  }
}

void hash_group(Sha256& h, const Group& g) {
  hash_attributes(h, g.id(), g.where());
  for (const std::string& name : g.children()) {
    H5O_info_t info;
    check(H5Oget_info_by_name2(g.id(), name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT), "inspect", g.where() + "/" + name);
    if (info.type == H5O_TYPE_GROUP) {
      h.update("group\n" + name + "\n");
      hash_group(h, g.group(name));
    } else if (info.type == H5O_TYPE_DATASET) {
      const Dataset d = g.dataset(name);
      Handle t = make(H5Dget_type(d.id()), H5Tclose, "get type of", d.where());
      Handle s = make(H5Dget_space(d.id()), H5Sclose, "get dataspace of", d.where());
      hash_values(h, "dataset", name, t.get(), s.get(), d.where(),
                  [&](hid_t mem, void* out) { return H5Dread(d.id(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out); });
      hash_attributes(h, d.id(), d.where());
    } else {
      throw Error(fmt::format("HDF5: '{}/{}' is neither a group nor a dataset", g.where(), name));
    }
  }
}

}  // namespace

std::string Group::content_digest() const {
  Sha256 h;
  hash_group(h, *this);
  return h.hex();
}

void Group::seal() { set_attribute(kSealAttribute, content_digest()); }

void Group::verify_seal(const std::string& what) const {
  if (!has_attribute(kSealAttribute))
    throw Error(fmt::format("{} '{}' has no content checksum (attribute {}); porelab reads only files it wrote and sealed", what, where_,
                            kSealAttribute));
  const std::string stored = string_attribute(kSealAttribute), actual = content_digest();
  if (stored != actual)
    throw Error(fmt::format("{} '{}' is damaged or was changed after it was written (content SHA-256 {}, recorded {})", what, where_,
                            actual.substr(0, 16), stored.substr(0, 16)));
}

// ---- files ---------------------------------------------------------------------------------

File::File(Handle h, std::filesystem::path p) : Group(std::move(h), p.string() + ":/", p.string()), path_(std::move(p)) {}

File File::create(const std::filesystem::path& path) {
  quiet();
  // the 1.8 file format: checksummed superblock (v2), object headers, B-trees and heaps, so that
  // damaged metadata is reported instead of trusted.  (The 1.10 format adds file-consistency
  // flags: a file whose writer was killed then cannot be opened without h5clear, so it is not used.)
  Handle fapl = make(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create file access properties for", path.string());
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), "set format bounds for", path.string());
  return File(make(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, "create file", path.string()), path);
}

File File::open(const std::filesystem::path& path, Mode mode) {
  quiet();
  const unsigned flags = mode == Mode::read ? H5F_ACC_RDONLY : H5F_ACC_RDWR;
  const char* what = mode == Mode::read ? "open file for reading" : "open file for writing";
  return File(make(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose, what, path.string()), path);
}

void File::flush() { check(H5Fflush(id(), H5F_SCOPE_GLOBAL), "flush", path_.string()); }

void File::close() {
  if (!handle_.valid()) return;
  flush();
  check(H5Fclose(handle_.release()), "close", path_.string());
}

}  // namespace porelab::h5
