// A versioned binary archive for checkpoints: one `serialize(archive, value)` routine per struct
// lists its fields once, and the same routine both writes (ArchiveWriter) and reads
// (ArchiveReader), so the two can never disagree. Values are stored as the machine holds them
// (little-endian on x86-64); a reader refuses a truncated or impossible file with IoError.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"

namespace celldry {

class ArchiveWriter {
 public:
  static constexpr bool reading = false;
  template <class T>
  void operator()(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      const std::uint8_t b = v ? 1 : 0;
      out_.append(reinterpret_cast<const char*>(&b), 1);
    } else if constexpr (std::is_same_v<T, std::string>) {
      (*this)(static_cast<std::uint64_t>(v.size()));
      out_.append(v);
    } else if constexpr (std::is_trivially_copyable_v<T>) {
      out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
    } else {
      serialize(*this, v);
    }
  }
  template <class T>
  void operator()(const std::vector<T>& v) {
    (*this)(static_cast<std::uint64_t>(v.size()));
    if constexpr (std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>) {
      if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    } else {
      for (const auto& x : v) (*this)(x);
    }
  }
  void raw(const char* p, std::size_t n) { out_.append(p, n); }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class ArchiveReader {
 public:
  static constexpr bool reading = true;
  ArchiveReader(const std::string& bytes, std::string source) : b_(bytes), source_(std::move(source)) {}
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t b = 0;
      (*this)(b);
      v = b != 0;
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::uint64_t n = 0;
      (*this)(n);
      need(n);
      v = b_.substr(at_, n);
      at_ += n;
    } else if constexpr (std::is_trivially_copyable_v<T>) {
      need(sizeof(T));
      std::memcpy(&v, b_.data() + at_, sizeof(T));
      at_ += sizeof(T);
    } else {
      serialize(*this, v);
    }
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    std::uint64_t n = 0;
    (*this)(n);
    if (n > b_.size()) fail("an array length is impossible");
    if constexpr (std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>) {
      if (n > b_.size() / sizeof(T) + 1) fail("an array length is impossible");
      need(n * sizeof(T));
      v.resize(n);
      if (n) std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
      at_ += n * sizeof(T);
    } else {
      v.resize(n);
      for (auto& x : v) (*this)(x);
    }
  }
  void raw(char* p, std::size_t n) {
    need(n);
    std::memcpy(p, b_.data() + at_, n);
    at_ += n;
  }
  std::size_t at() const { return at_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw IoError(fmt::format("checkpoint '{}' cannot be read: {}", source_, why));
  }

 private:
  void need(std::size_t n) const {
    if (at_ + n > b_.size() || at_ + n < at_) fail("the file is truncated");
  }
  const std::string& b_;
  std::string source_;
  std::size_t at_ = 0;
};

}  // namespace celldry
