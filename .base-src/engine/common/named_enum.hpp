// An enum's values and their names in one table, and the look-ups a hand-written switch used to
// do both ways: Name(value) and Parse(text) -> optional. Plain C++ (no JSON), so every layer can
// use it:
//
//   inline constexpr NamedEnum<Mode, 2> kModeNames({{{Mode::kA, "a"}, {Mode::kB, "b"}}});
//   static_assert(kModeNames.IsDense());   // every enumerator 0..N-1 named, in order
//   kModeNames.Name(Mode::kB) == "b";  kModeNames.Parse("a") == Mode::kA;
//
// A switch made the compiler warn when an enumerator was added; IsDense() keeps that check for
// enums numbered from 0 (or from `first`) without gaps: add the enumerator and its entry together.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace cablessail::engine {

template <typename E, std::size_t N>
class NamedEnum {
 public:
  struct Entry {
    E value;
    const char* name;  // a string literal
  };

  constexpr explicit NamedEnum(std::array<Entry, N> entries) : entries_(entries) {}

  // The name of `value`; "" for a value the table lacks (IsDense() rules that out).
  constexpr const char* Name(E value) const {
    for (const Entry& e : entries_) {
      if (e.value == value) return e.name;
    }
    return "";
  }
  // The value named `name` exactly; nullopt for anything else.
  constexpr std::optional<E> Parse(std::string_view name) const {
    for (const Entry& e : entries_) {
      if (name == e.name) return e.value;
    }
    return std::nullopt;
  }
  // Every name in table order, joined: "a, b" (for messages that list the allowed values).
  std::string Names(std::string_view separator = ", ") const {
    std::string out;
    for (const Entry& e : entries_) {
      if (!out.empty()) out += separator;
      out += e.name;
    }
    return out;
  }
  // The values in table order.
  constexpr std::array<E, N> Values() const {
    std::array<E, N> values{};
    for (std::size_t i = 0; i < N; ++i) values[i] = entries_[i].value;
    return values;
  }
  constexpr const std::array<Entry, N>& entries() const { return entries_; }
  static constexpr std::size_t size() { return N; }

  // True when entry i holds the enumerator numbered first + i, with a distinct non-empty name:
  // for a static_assert beside the table.
  constexpr bool IsDense(long long first = 0) const {
    for (std::size_t i = 0; i < N; ++i) {
      if (static_cast<long long>(entries_[i].value) != first + static_cast<long long>(i)) {
        return false;
      }
      if (std::string_view(entries_[i].name).empty()) return false;
      for (std::size_t j = 0; j < i; ++j) {
        if (std::string_view(entries_[j].name) == entries_[i].name) return false;
      }
    }
    return true;
  }

 private:
  std::array<Entry, N> entries_;
};

}  // namespace cablessail::engine
