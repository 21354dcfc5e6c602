#pragma once
/// INTERNAL (not installed as public API): strict JSON field reading/writing for the scene
/// `…Config` structs. Each config lists its fields once in a `VisitFields(V&, Config&)`
/// template; FieldReader and FieldWriter walk that list, so the accepted keys, the ranges and
/// the written defaults can never disagree.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace hvt::scenes::internal {

/// "<source>: scene '<name>'" or "scene '<name>' config" when there is no file.
std::string SceneContext(const std::string& scene, const std::string& source);

/// Throws core::InputError "<context>: field '<field>' <what>".
[[noreturn]] void FailField(const std::string& context, const std::string& field,
                            const std::string& what);

/// Reads fields from a JSON object; rejects wrong types, out-of-range values and (in
/// Finish()) unknown keys. Every failure throws core::InputError naming context and field.
class FieldReader {
 public:
  FieldReader(const nlohmann::json& j, std::string context);

  void Num(const char* key, double& x, double lo, double hi, const char* unit = "");
  void Int(const char* key, int& x, int lo, int hi);
  void Bool(const char* key, bool& x);
  /// A 3-vector [x, y, z]; `unit` → normalised, rejected when its norm is < 1e-9.
  void Vec3(const char* key, Eigen::Vector3d& x, double lo, double hi, bool unit);
  void List(const char* key, std::vector<double>& x, double lo, double hi, size_t min_n,
            size_t max_n, const char* unit = "");
  /// Throws when the object had keys no visitor asked for, listing the accepted keys.
  void Finish() const;
  const std::string& context() const { return context_; }

 private:
  const nlohmann::json* Find(const char* key);
  const nlohmann::json& j_;
  std::string context_;
  std::vector<std::string> accepted_;
};

/// Writes fields into a JSON object (used for the default config files and ToJson()).
class FieldWriter {
 public:
  void Num(const char* key, double& x, double, double, const char* = "") { j[key] = x; }
  void Int(const char* key, int& x, int, int) { j[key] = x; }
  void Bool(const char* key, bool& x) { j[key] = x; }
  void Vec3(const char* key, Eigen::Vector3d& x, double, double, bool) {
    j[key] = {x.x(), x.y(), x.z()};
  }
  void List(const char* key, std::vector<double>& x, double, double, size_t, size_t,
            const char* = "") {
    j[key] = x;
  }
  nlohmann::json j = nlohmann::json::object();
};

/// Parses `json` into a Config with the given visitor; throws core::InputError.
template <class Config>
Config ReadConfig(const nlohmann::json& json, const std::string& context) {
  Config c;
  FieldReader r(json, context);
  VisitFields(r, c);
  r.Finish();
  return c;
}

template <class Config>
nlohmann::json WriteConfig(const Config& config) {
  Config c = config;
  FieldWriter w;
  VisitFields(w, c);
  return w.j;
}

}  // namespace hvt::scenes::internal
