#pragma once
/// \file errors.h
/// The exceptions the library throws. The library never prints and never exits.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace rdmesh {

/// The input surface (mesh or description) cannot be meshed as given.
/// `face` and `vertex` name the offending element when there is one (else −1).
class InvalidInputError : public std::invalid_argument {
 public:
  explicit InvalidInputError(const std::string& what, std::int64_t face = -1,
                             std::int64_t vertex = -1)
      : std::invalid_argument(what), face_(face), vertex_(vertex) {}
  std::int64_t face() const { return face_; }
  std::int64_t vertex() const { return vertex_; }

 private:
  std::int64_t face_;
  std::int64_t vertex_;
};

/// The criteria or options are out of range (size ≤ 0, angle above the guaranteed bound
/// without `force`, a budget the estimate already exceeds, …).
class CriteriaError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file cannot be read or written, or its content cannot be parsed.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A surface oracle failed (for example the ray-tracing device could not be created).
class OracleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A broken internal invariant: a bug. The message carries what is needed to reproduce it
/// (coordinates at 17 digits, the facet, the seed).
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace rdmesh
