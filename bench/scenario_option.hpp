#pragma once
// A benchmark's scenario file (--map, or bench_paths_scenario's argument): loaded, or its error
// printed on stderr under the tool's name and nullopt, for the caller to exit 2 as site_decider does.
#include <cstdio>
#include <optional>
#include <string>

#include "lunarsite/errors.hpp"
#include "lunarsite/scenario.hpp"

inline std::optional<lunarsite::Scenario> load_bench_scenario(const char* tool, const std::string& path) {
  try {
    return lunarsite::load_scenario(path);
  } catch (const lunarsite::Error& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return std::nullopt;
  }
}
