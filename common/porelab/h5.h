// The one thin layer over the HDF5 C API (1.10).  Files are created in the HDF5 1.8 format
// (checksummed metadata), strings are fixed-length (variable-length ones are
// refused on reading: their heap is not checked), every size read from a file is bounded before
// anything is allocated, and a group can carry a SHA-256 of its content (seal / verify_seal).  Files, groups and datasets are move-only values
// that close their hid_t on destruction; every failing call throws porescale::Error naming the
// operation, the object (file:/path) and HDF5's own innermost reason.  HDF5's automatic error
// printing to stderr is switched off: the message is ours.
//
// Supported element types: double, int64_t, int32_t, uint32_t, uint8_t (native layout on disk).
// Arrays are row-major; a 2-D dataset of N rows x C columns is written from N*C contiguous values,
// so std::vector<Vec3> goes in as N x 3 (see data_of / the Vec3 overloads).
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "porelab/types.h"

namespace porelab::h5 {

// Limits on what is read from a file (its sizes may be damaged): one dataset or attribute, and
// one string.
inline constexpr size_t kMaxReadBytes = size_t(16) << 30;
inline constexpr size_t kMaxStringBytes = size_t(64) << 20;

template <class T>
struct Type;  // native HDF5 type of T; defined for the supported element types
template <> struct Type<double> { static hid_t id() { return H5T_NATIVE_DOUBLE; } };
template <> struct Type<int64_t> { static hid_t id() { return H5T_NATIVE_INT64; } };
template <> struct Type<int32_t> { static hid_t id() { return H5T_NATIVE_INT32; } };
template <> struct Type<uint32_t> { static hid_t id() { return H5T_NATIVE_UINT32; } };
template <> struct Type<uint8_t> { static hid_t id() { return H5T_NATIVE_UINT8; } };

// Throws Error("HDF5: cannot <what> '<where>' (<innermost HDF5 reason>)").
[[noreturn]] void fail(const std::string& what, const std::string& where);

// An owned identifier with its close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }  // the caller closes it

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Anything that carries attributes (file root, group, dataset).  `where()` is "file:/path".
class Object {
 public:
  hid_t id() const { return handle_.get(); }
  const std::string& where() const { return where_; }

  bool has_attribute(const std::string& name) const;
  void set_attribute(const std::string& name, const std::string& value);
  void set_attribute(const std::string& name, double value);
  void set_attribute(const std::string& name, int64_t value);
  void set_attribute(const std::string& name, int value) { set_attribute(name, static_cast<int64_t>(value)); }
  void set_attribute(const std::string& name, const std::vector<double>& values);
  std::string string_attribute(const std::string& name) const;
  double double_attribute(const std::string& name) const;
  int64_t int_attribute(const std::string& name) const;
  std::vector<double> doubles_attribute(const std::string& name) const;

 protected:
  Object() = default;
  Object(Handle h, std::string where) : handle_(std::move(h)), where_(std::move(where)) {}
  Handle handle_;
  std::string where_;
};

class Dataset : public Object {
 public:
  Dataset(Handle h, std::string where) : Object(std::move(h), std::move(where)) {}
  std::vector<hsize_t> dims() const;
  // Appends n values to an extendible 1-D dataset (Group::create_series).
  template <class T>
  void append(const T* values, size_t n) { append_raw(Type<T>::id(), values, n); }
  template <class T>
  void append(T value) { append_raw(Type<T>::id(), &value, 1); }
  // Reads the whole dataset, converting to T; `dims` receives its shape.
  template <class T>
  std::vector<T> read(std::vector<hsize_t>* dims = nullptr) const {
    const std::vector<hsize_t> d = this->dims();
    const size_t n = elements_to_read(sizeof(T));
    std::vector<T> out(n);
    read_raw(Type<T>::id(), out.data(), n);
    if (dims) *dims = d;
    return out;
  }

 private:
  void append_raw(hid_t type, const void* values, size_t n);
  size_t elements_to_read(size_t element_size) const;  // prod(dims), refused beyond kMaxReadBytes
  void read_raw(hid_t type, void* out, size_t n) const;
};

class Group : public Object {
 public:
  Group(Handle h, std::string where, std::string file) : Object(std::move(h), std::move(where)), file_(std::move(file)) {}

  // A link directly in this group (one path component) or a relative path ("a/b/c"): true when
  // every component exists.
  bool exists(const std::string& name) const;
  Group group(const std::string& name) const;           // open; throws when missing
  Group create_group(const std::string& name);          // throws when present
  Group require_group(const std::string& name);         // open or create
  void remove(const std::string& name);                 // unlink (space is not reclaimed)
  std::vector<std::string> children() const;            // link names, in name order
  Dataset dataset(const std::string& name) const;

  // Writes a dataset of shape dims (row-major) from n = prod(dims) values.
  template <class T>
  Dataset write(const std::string& name, const T* data, const std::vector<hsize_t>& dims) {
    return write_raw(name, Type<T>::id(), data, dims);
  }
  template <class T>
  Dataset write(const std::string& name, const std::vector<T>& data) {
    return write_raw(name, Type<T>::id(), data.data(), {static_cast<hsize_t>(data.size())});
  }
  template <class T>
  Dataset write(const std::string& name, const std::vector<T>& data, size_t rows, size_t cols);
  Dataset write(const std::string& name, const std::vector<Vec3>& data);  // N x 3
  Dataset write(const std::string& name, const std::vector<Quat>& data);  // N x 4, columns w x y z
  Dataset write_strings(const std::string& name, const std::vector<std::string>& values);

  template <class T>
  std::vector<T> read(const std::string& name, std::vector<hsize_t>* dims = nullptr) const {
    return dataset(name).read<T>(dims);
  }
  std::vector<Vec3> read_vec3(const std::string& name) const;  // N x 3 -> N vectors
  std::vector<std::string> read_strings(const std::string& name) const;

  // Content checksum: SHA-256 over every dataset and attribute below this group (names, types,
  // shapes and values, in name order), except the attribute `content_sha256` itself.  seal()
  // stores it as that attribute; verify_seal() recomputes it and throws Error "<what> '<where>' is
  // damaged or was changed ..." on a mismatch, or "... has no content checksum" without one.
  std::string content_digest() const;
  void seal();
  void verify_seal(const std::string& what) const;

  // An empty extendible (unlimited, chunked) 1-D dataset of T, for time series rows.
  template <class T>
  Dataset create_series(const std::string& name, hsize_t chunk = 256) {
    return create_series_raw(name, Type<T>::id(), chunk);
  }

 protected:
  std::string child(const std::string& name) const;
  Dataset write_raw(const std::string& name, hid_t type, const void* data, const std::vector<hsize_t>& dims);
  Dataset create_series_raw(const std::string& name, hid_t type, hsize_t chunk);
  std::string file_;
};

template <class T>
Dataset Group::write(const std::string& name, const std::vector<T>& data, size_t rows, size_t cols) {
  if (data.size() != rows * cols)
    fail("write " + std::to_string(rows) + " x " + std::to_string(cols) + " dataset from " +
             std::to_string(data.size()) + " values",
         child(name));
  return write_raw(name, Type<T>::id(), data.data(), {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)});
}

// An open file; its root group.  Closed (with everything still open in it) on destruction.
class File : public Group {
 public:
  enum class Mode { read, read_write };
  static File create(const std::filesystem::path& path);  // truncates
  static File open(const std::filesystem::path& path, Mode mode = Mode::read);
  // Writes everything buffered to the file, so a process killed afterwards leaves it valid.
  void flush();
  // Flushes and closes now, reporting a failure (the destructor cannot); the File is then empty.
  void close();
  const std::filesystem::path& path() const { return path_; }

 private:
  File(Handle h, std::filesystem::path p);
  std::filesystem::path path_;
};

}  // namespace porelab::h5
