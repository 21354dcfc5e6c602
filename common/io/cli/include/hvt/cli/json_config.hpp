#pragma once
/// A JSON settings file applied through a CLI11 app's own options, so that every value in the
/// file passes the same validators (ranges, names, accepted values) as the flag on the command
/// line — one code path — and a refusal names the file and the key.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"

namespace hvt::cli {

/// One accepted key of a settings file and the long flag (without "--") it sets.
struct ConfigKey {
  std::string key, flag;
};

namespace internal {

inline std::string ScalarText(const nlohmann::json& v, const std::string& where) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer() || v.is_number_unsigned() || v.is_number_float()) return v.dump();
  throw core::InputError(where + ": expected a string or a number, got " + v.type_name());
}

}  // namespace internal

/// Parses the text of a settings file (a JSON object). Throws core::InputError naming `source`
/// when it is not JSON or not an object.
inline nlohmann::json ParseJsonObject(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(source + ": not valid JSON: " + core::Printable(e.what(), 200));
  }
  if (!j.is_object()) throw core::InputError(source + ": expected a JSON object");
  return j;
}

/// Sets `app`'s options from `j` (a JSON object): key K of `keys` gives its flag "--F" the
/// value as if typed on the command line (a string or number as its text; true/false for a
/// flag; an array as the flag repeated). Then parses them with `app`, so the options' own
/// validators run. Throws core::InputError "SOURCE: key 'K': reason" for an unknown key, a
/// value of the wrong JSON type, or a value the flag refuses.
inline void ApplyJsonConfig(CLI::App& app, const nlohmann::json& j, const std::string& source,
                            const std::vector<ConfigKey>& keys) {
  if (!j.is_object()) throw core::InputError(source + ": expected a JSON object");
  std::vector<std::string> args;  // in command-line order
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string where = source + ": key '" + core::Printable(it.key()) + "'";
    const auto k = std::find_if(keys.begin(), keys.end(),
                                [&](const ConfigKey& c) { return c.key == it.key(); });
    if (k == keys.end()) {
      std::string accepted;
      for (const ConfigKey& c : keys) accepted += (accepted.empty() ? "" : ", ") + c.key;
      throw core::InputError(where + " is unknown; accepted: " + accepted);
    }
    const CLI::Option* opt = app.get_option_no_throw("--" + k->flag);
    HVT_DEMAND(opt != nullptr, "settings key " + k->key + " names no flag --" + k->flag);
    const std::string flag = "--" + k->flag;
    const nlohmann::json& v = it.value();
    if (opt->get_expected_min() == 0) {  // a flag: true or false
      if (!v.is_boolean()) {
        throw core::InputError(where + ": expected true or false, got " + v.dump());
      }
      args.push_back(flag + (v.get<bool>() ? "=true" : "=false"));
    } else if (v.is_array()) {
      for (const auto& e : v) {
        args.push_back(flag);
        args.push_back(internal::ScalarText(e, where));
      }
    } else {
      args.push_back(flag);
      args.push_back(internal::ScalarText(v, where));
    }
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes the vector last-first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    // Name the key whose flag the message names (the longest match: --peer-timeout, not --peer).
    std::string what = e.what(), key;
    std::size_t best = 0;
    for (const ConfigKey& c : keys) {
      const std::string f = "--" + c.flag;
      if (f.size() > best && what.find(f) != std::string::npos) {
        best = f.size();
        key = c.key;
      }
    }
    throw core::InputError(source + (key.empty() ? "" : ": key '" + key + "'") + ": " +
                           core::Printable(what, 300));
  }
}

}  // namespace hvt::cli
