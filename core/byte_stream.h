// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Bytes of the messages between the processes of a distributed run
// (core/distributed.h): values appended in order by ByteWriter and read back
// in the same order by ByteReader. Both processes run the same executable,
// so trivially copyable values travel as their bytes; a message that ends
// early throws std::runtime_error (never reads past its end).

#include <Eigen/Core>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace aat {

class ByteWriter {
 public:
  template <typename T>
  ByteWriter& Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
    return *this;
  }
  ByteWriter& PutString(const std::string& s) {
    Put<uint64_t>(s.size());
    bytes_.append(s);
    return *this;
  }
  template <typename T>
  ByteWriter& PutVector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put<uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()),
                  v.size() * sizeof(T));
    return *this;
  }
  template <typename Scalar, int Rows, int Cols>
  ByteWriter& PutMatrix(const Eigen::Matrix<Scalar, Rows, Cols>& m) {
    static_assert(Rows > 0 && Cols > 0, "fixed-size matrices only");
    bytes_.append(reinterpret_cast<const char*>(m.data()),
                  sizeof(Scalar) * Rows * Cols);
    return *this;
  }
  ByteWriter& PutRaw(const void* data, size_t n) {
    bytes_.append(static_cast<const char*>(data), n);
    return *this;
  }

  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, Advance(sizeof(T)), sizeof(T));
    return value;
  }
  std::string GetString() {
    const uint64_t n = Get<uint64_t>();
    return std::string(Advance(n), n);
  }
  template <typename T>
  std::vector<T> GetVector() {
    static_assert(std::is_trivially_copyable_v<T>);
    const uint64_t n = Get<uint64_t>();
    if (n > (bytes_.size() - position_) / (sizeof(T) > 0 ? sizeof(T) : 1)) {
      throw std::runtime_error("message ends before its declared length");
    }
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), Advance(n * sizeof(T)), n * sizeof(T));
    return v;
  }
  template <typename Scalar, int Rows, int Cols>
  void GetMatrix(Eigen::Matrix<Scalar, Rows, Cols>* m) {
    std::memcpy(m->data(),
                Advance(sizeof(Scalar) * Rows * Cols),
                sizeof(*m->data()) * Rows * Cols);
  }
  void GetRaw(void* data, size_t n) {
    if (n > 0) std::memcpy(data, Advance(n), n);
  }
  bool AtEnd() const { return position_ == bytes_.size(); }

 private:
  const char* Advance(uint64_t n) {
    if (n > bytes_.size() - position_) {
      throw std::runtime_error("message ends early (" +
                               std::to_string(bytes_.size()) + " bytes)");
    }
    const char* p = bytes_.data() + position_;
    position_ += n;
    return p;
  }
  const std::string& bytes_;
  size_t position_ = 0;
};

}  // namespace aat
