// The binary form of the state a checkpoint keeps (cli/checkpoint.h): values and arrays as
// their bytes, each array with its element count and element size, so that a checkpoint read
// by a program whose arrays differ fails with a message instead of reading garbage. Host byte
// order: a checkpoint is read back by the same program (the checkpoint checks that).
#pragma once

#include <cstdint>
#include <cstring>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/model.h"

namespace droplet {

// A checkpoint that cannot be read: truncated, or not of this program's layout.
struct StateError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class StateWriter {
 public:
  explicit StateWriter(std::ostream& out) : out_(out) {}

  template <typename T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <typename T>
  void array(const std::vector<T>& values) {
    value(std::uint64_t(values.size()));
    value(std::uint32_t(sizeof(T)));
    if constexpr (std::is_same_v<T, Vec3>) {
      static_assert(sizeof(Vec3) == 3 * sizeof(double));
      // values.data(), not values.data()->data(): an empty array has no first element to ask.
      out_.write(reinterpret_cast<const char*>(values.data()),
                 static_cast<std::streamsize>(values.size() * sizeof(Vec3)));
    } else if constexpr (std::is_same_v<T, bool>) {
      static_assert(!std::is_same_v<T, bool>, "std::vector<bool> has no bytes to write");
    } else {
      static_assert(std::is_trivially_copyable_v<T>);
      out_.write(reinterpret_cast<const char*>(values.data()),
                 static_cast<std::streamsize>(values.size() * sizeof(T)));
    }
  }
  void text(std::string_view s) {
    value(std::uint64_t(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

 private:
  std::ostream& out_;
};

class StateReader {
 public:
  // `what` names the data in messages ("<path>: simulation state").
  StateReader(std::string_view bytes, std::string what) : in_(bytes), what_(std::move(what)) {}

  template <typename T>
  void value(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof v, "a value");
    std::memcpy(&v, in_.data() + at_, sizeof v);
    at_ += sizeof v;
  }
  template <typename T>
  T value() {
    T v{};
    value(v);
    return v;
  }
  template <typename T>
  void array(std::vector<T>& values) {
    const auto count = value<std::uint64_t>();
    const auto size = value<std::uint32_t>();
    if (size != sizeof(T))
      fail("an array of elements of " + std::to_string(size) + " bytes where this program has " +
           std::to_string(sizeof(T)));
    if (count > (in_.size() - at_) / sizeof(T))
      fail("an array of " + std::to_string(count) + " elements");
    values.resize(count);
    if (count > 0)
      std::memcpy(static_cast<void*>(values.data()), in_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
  }
  std::string text() {
    const auto size = value<std::uint64_t>();
    need(size, "a text");
    std::string s(in_.substr(at_, size));
    at_ += size;
    return s;
  }
  bool at_end() const { return at_ == in_.size(); }
  std::size_t remaining() const { return in_.size() - at_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw StateError(what_ + ": " + what + " at byte " + std::to_string(at_) +
                     " (truncated, or written by another program)");
  }

 private:
  void need(std::uint64_t bytes, const char* what) const {
    if (bytes > in_.size() - at_) fail(std::string("ends in ") + what);
  }
  std::string_view in_;
  std::size_t at_ = 0;
  std::string what_;
};

}  // namespace droplet
