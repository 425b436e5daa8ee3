#pragma once
/// @file dispersion.hpp
/// Dispersion campaigns (docs/campaigns.md): a YAML spec of distributions for the vehicle
/// and its initial state, cases drawn from it reproducibly, and one JSON line per case.
///
/// Case k's draws depend only on (the spec's master seed, k): any case can be re-run alone
/// and gives the same bytes. The draws use the library's own generator (SplitMix64) and
/// samplers, not the standard library's distributions, whose output the C++ standard leaves
/// to each implementation.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lunarsite/plan.hpp"
#include "lunarsite/scenario.hpp"

namespace lunarsite {

/// A distribution of one dispersed variable.
struct Distribution {
  enum class Kind { kNormal, kUniform, kTruncatedNormal };
  Kind kind = Kind::kNormal;
  double mean = 0.0, sd = 0.0;    ///< kNormal, kTruncatedNormal
  double low = 0.0, high = 0.0;   ///< kUniform; the truncation of kTruncatedNormal
};

/// The variables a campaign may disperse, in the order they are drawn.
///   m0, m_min, isp, h0: the vehicle's (SI, as in the scenario's vehicle section);
///   thrust_scale: multiplies the main thrust bounds td_min and td_max;
///   velocity_east, velocity_north, velocity_up: the lander's velocity, m/s (a horizontal one
///   makes each case a moving lander's footprint, docs/moving-lander.md).
inline constexpr const char* kDispersionVariables[] = {"m0", "m_min", "isp", "thrust_scale", "h0",
                                                       "velocity_east", "velocity_north", "velocity_up"};

struct DispersionSpec {
  std::string source;       ///< file name, for messages
  std::uint64_t seed = 0;   ///< the master seed
  long cases = 0;           ///< the campaign's size (cases 0 .. cases-1)
  /// The dispersed variables, in kDispersionVariables order; the others keep the mission's values.
  std::vector<std::pair<std::string, Distribution>> variables;
};

/// Parses a dispersion spec (YAML). Throws ScenarioError naming the file, line and key.
DispersionSpec parse_dispersions(const std::string& text, const std::string& name);
DispersionSpec load_dispersions(const std::string& path);

/// Case k's seed: SplitMix64 of the master seed and k.
std::uint64_t case_seed(std::uint64_t master, long index);

/// One case: the draws and the mission they make.
struct DispersedCase {
  long index = 0;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, double>> values;  ///< each dispersed variable's draw
  Mission mission;                                     ///< the base mission with the draws applied
  std::string invalid;  ///< non-empty: the draws make an invalid vehicle (e.g. m_min >= m0), with the reason
};

/// Case `index`'s draws alone (0 <= index < spec.cases, else InvalidParameter).
std::vector<std::pair<std::string, double>> draw(const DispersionSpec& spec, long index);

/// Throws InvalidParameter("reachable.radius") when the base mission gives a radius: every
/// case solves its own reach.
void check_campaign(const Mission& base, const DispersionSpec& spec);

/// Draws case `index` (0 <= index < spec.cases) from the base mission. Throws InvalidParameter
/// for an index out of range, or as check_campaign.
DispersedCase disperse(const Mission& base, const DispersionSpec& spec, long index);

struct CaseResult {
  std::string status;  ///< to_string(PlanStatus), or "invalid_case"
  std::string line;    ///< the JSON line, with its newline
  /// For "reach_failed": the footprint's status (a moving lander: "ground_point_outside",
  /// "cannot_land", ...) or else the reach's ("cannot_land", "time_limit", ...); empty otherwise.
  std::string cause;
};

/// Plans one case (an invalid vehicle is an outcome, not an error) and renders its JSON line:
/// the case, its seed and draws, the status, the reach or footprint, the chosen and refined
/// sites. Compact, keys sorted, no timings: the same case gives the same bytes.
CaseResult run_case(const Mission& base, const DispersionSpec& spec, long index);

}  // namespace lunarsite
