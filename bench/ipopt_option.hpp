#pragma once
// --ipopt NAME=VALUE (repeatable; or an option of another name) for the benches: extra Ipopt
// options (IpoptOptions::extra, each set as the type Ipopt registered it with; a name Ipopt does
// not have or a value it refuses fails the solve). A value without '=' or with an empty name is
// refused by the parser.
#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

inline void add_ipopt_option(CLI::App& app, std::vector<std::pair<std::string, std::string>>& extra,
                             const std::string& name = "--ipopt",
                             const std::string& help = "an Ipopt option NAME=VALUE (repeatable)") {
  app.add_option_function<std::vector<std::string>>(name, [&extra, name](const std::vector<std::string>& kvs) {
        for (const std::string& kv : kvs) {
          const auto eq = kv.find('=');
          if (eq == std::string::npos || eq == 0) throw CLI::ValidationError(name, "takes NAME=VALUE, not " + kv);
          extra.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
        }
      }, help)
      ->allow_extra_args(false);
}
