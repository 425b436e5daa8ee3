#pragma once
/// @file errors.hpp
/// Typed errors of the lunarsite library. Every public call either returns a
/// result or throws one of these (all derive from lunarsite::Error, itself a
/// std::runtime_error). Outcomes that are answers, not faults (no reachable
/// site, cannot land softly) are reported in result types, not thrown.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace lunarsite {

/// Base of every exception the library throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A vehicle or problem parameter is out of its valid range. field() names it.
class InvalidParameter : public Error {
 public:
  InvalidParameter(std::string field, const std::string& what)
      : Error("invalid parameter '" + field + "': " + what), field_(std::move(field)) {}
  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

/// An obstacle is malformed. index() is its position in the obstacle list.
class InvalidObstacle : public Error {
 public:
  InvalidObstacle(std::size_t index, const std::string& what)
      : Error("invalid obstacle #" + std::to_string(index) + ": " + what), index_(index) {}
  std::size_t index() const noexcept { return index_; }

 private:
  std::size_t index_;
};

/// A problem exceeds a configured size or work budget (planner size guard).
class LimitExceeded : public Error {
 public:
  using Error::Error;
};

/// The caller's cancellation callback asked to stop (PlannerOptions::cancel).
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled by the caller") {}
};

}  // namespace lunarsite
