// Range checks on option text for site_decider and the benches, with readable messages: CLI11's
// own PositiveNumber and Range print the whole double range ("not in range 0.000000 to 1797...").
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace cli_checks {

/// A finite number above `lo` (or at least `lo` when !lo_open); `what` names the expected value.
/// `name` is the validator's tag in --help (e.g. POSITIVE).
inline CLI::Validator number(const std::string& what, double lo, bool lo_open, const std::string& name = "") {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(s, &used);
        } catch (const std::out_of_range&) {  // 1e400, 1e-400: a number no double holds
          return "'" + s + "' is beyond a double's range (magnitude 2.2e-308 to 1.8e308, or 0); expected " + what;
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.size() || s.empty()) return "'" + s + "' is not a number; expected " + what;
        if (!std::isfinite(v)) return "'" + s + "' is not finite; expected " + what;
        if (lo_open ? !(v > lo) : !(v >= lo)) return s + " is out of range; expected " + what;
        return {};
      },
      name.empty() ? what : name);
}

/// A whole number in [lo, hi].
inline CLI::Validator whole(const std::string& what, long lo, long hi) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        std::size_t used = 0;
        long v = 0;
        try {
          v = std::stol(s, &used);
        } catch (const std::out_of_range&) {  // a whole number, but too long for any bound
          return s + " is out of range; expected " + what;
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.size() || s.empty()) return "'" + s + "' is not a whole number; expected " + what;
        if (v < lo || v > hi) return s + " is out of range; expected " + what;
        return {};
      },
      what);
}

inline const CLI::Validator kPositive = number("a number > 0", 0, true, "POSITIVE");
inline const CLI::Validator kNonNegative = number("a number >= 0", 0, false, "NONNEGATIVE");

}  // namespace cli_checks
