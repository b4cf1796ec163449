// core/byte_stream: the in-memory byte format of checkpoints, a stream of
// plain values and arrays. State classes serialise themselves into it
// (save/load members); io/checkpoint puts the bytes on disk. Every type
// written byte by byte must be trivially copyable and free of padding that
// could hold garbage, so that a checkpoint is deterministic: value() and
// array() check the first at compile time; the owners of padded-looking
// structs check the second with static_asserts next to the struct.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace partflow {

/// A stream that cannot be read as what it claims to be (truncated,
/// corrupt, another version, another dimension).
class ByteStreamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "only trivially copyable values are saved byte by byte");
    const auto* b = reinterpret_cast<const unsigned char*>(&v);
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>, "only trivially copyable arrays are saved byte by byte");
    value<std::uint64_t>(v.size());
    const auto* b = reinterpret_cast<const unsigned char*>(v.data());
    bytes_.insert(bytes_.end(), b, b + v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value<std::uint64_t>(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

class ByteReader {
 public:
  /// `name` (a file name) is used in error messages only.
  ByteReader(std::vector<unsigned char> bytes, std::string name) : name_(std::move(name)), bytes_(std::move(bytes)) {}

  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> array() {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = value<std::uint64_t>();
    if (n > (bytes_.size() - pos_) / std::max<std::size_t>(1, sizeof(T))) fail("array length");
    std::vector<T> v(n);
    // An empty vector's data() may be null, and memcpy from or to null is undefined even for 0 bytes
    // (UBSan nonnull-attribute; found by fuzz/checkpoint_fuzzer).
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  /// An array that must hold exactly `expected` elements (state arrays of
  /// one length, so that a damaged stream cannot leave them inconsistent).
  template <class T>
  std::vector<T> array_of_length(std::size_t expected, const char* what) {
    std::vector<T> v = array<T>();
    if (v.size() != expected)
      fail(std::string(what) + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(expected));
    return v;
  }
  std::string text() {
    const auto n = value<std::uint64_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  bool at_end() const { return pos_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& what) const {
    throw ByteStreamError(name_ + ": corrupt or incompatible checkpoint (" + what + ")");
  }

 private:
  std::string name_;
  std::vector<unsigned char> bytes_;
  std::size_t pos_ = 0;
  void need(std::size_t n) const {
    if (bytes_.size() - pos_ < n) fail("truncated");
  }
};

}  // namespace partflow
