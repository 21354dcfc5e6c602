#include <cmath>
#include <sstream>

#include "config_fields_internal.hpp"
#include "hvt/core/error.hpp"

namespace hvt::scenes::internal {

namespace {

std::string Num2Str(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

std::string Range(double lo, double hi, const char* unit) {
  std::string s = "[" + Num2Str(lo) + ", " + Num2Str(hi) + "]";
  if (unit != nullptr && unit[0] != '\0') s += std::string(" ") + unit;
  return s;
}

}  // namespace

std::string SceneContext(const std::string& scene, const std::string& source) {
  if (source.empty()) return "scene '" + scene + "' config";
  return source + ": scene '" + scene + "'";
}

void FailField(const std::string& context, const std::string& field, const std::string& what) {
  throw core::InputError(context + ": field '" + field + "' " + what);
}

FieldReader::FieldReader(const nlohmann::json& j, std::string context)
    : j_(j), context_(std::move(context)) {
  if (!j_.is_object() && !j_.is_null()) {
    throw core::InputError(context_ + ": the configuration must be a JSON object, got " +
                           std::string(j_.type_name()));
  }
}

const nlohmann::json* FieldReader::Find(const char* key) {
  accepted_.emplace_back(key);
  if (!j_.is_object()) return nullptr;
  auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

void FieldReader::Num(const char* key, double& x, double lo, double hi, const char* unit) {
  const nlohmann::json* v = Find(key);
  if (v == nullptr) return;
  if (!v->is_number()) {
    FailField(context_, key, "must be a number in " + Range(lo, hi, unit) + ", got " + v->dump());
  }
  const double value = v->get<double>();
  if (!std::isfinite(value) || value < lo || value > hi) {
    FailField(context_, key,
              "= " + Num2Str(value) + " is out of range; accepted " + Range(lo, hi, unit));
  }
  x = value;
}

void FieldReader::Int(const char* key, int& x, int lo, int hi) {
  const nlohmann::json* v = Find(key);
  if (v == nullptr) return;
  if (!v->is_number_integer()) {
    FailField(context_, key, "must be an integer in " + Range(lo, hi, "") + ", got " + v->dump());
  }
  const auto value = v->get<int64_t>();
  if (value < lo || value > hi) {
    FailField(context_, key,
              "= " + std::to_string(value) + " is out of range; accepted " + Range(lo, hi, ""));
  }
  x = static_cast<int>(value);
}

void FieldReader::Bool(const char* key, bool& x) {
  const nlohmann::json* v = Find(key);
  if (v == nullptr) return;
  if (!v->is_boolean()) FailField(context_, key, "must be true or false, got " + v->dump());
  x = v->get<bool>();
}

void FieldReader::Vec3(const char* key, Eigen::Vector3d& x, double lo, double hi, bool unit) {
  const nlohmann::json* v = Find(key);
  if (v == nullptr) return;
  const std::string expect = std::string("must be an array of 3 numbers, each in ") +
                             Range(lo, hi, "") + (unit ? " (a direction, not zero)" : "");
  if (!v->is_array() || v->size() != 3) FailField(context_, key, expect + ", got " + v->dump());
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    const auto& e = (*v)[static_cast<size_t>(i)];
    if (!e.is_number()) FailField(context_, key, expect + ", got " + v->dump());
    out[i] = e.get<double>();
    if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi) {
      FailField(context_, key, expect + ", got " + v->dump());
    }
  }
  if (unit) {
    if (out.norm() < 1e-9) FailField(context_, key, expect + ", got " + v->dump());
    out.normalize();
  }
  x = out;
}

void FieldReader::List(const char* key, std::vector<double>& x, double lo, double hi, size_t min_n,
                       size_t max_n, const char* unit) {
  const nlohmann::json* v = Find(key);
  if (v == nullptr) return;
  const std::string expect = "must be an array of " + std::to_string(min_n) + " to " +
                             std::to_string(max_n) + " numbers, each in " + Range(lo, hi, unit);
  if (!v->is_array() || v->size() < min_n || v->size() > max_n) {
    FailField(context_, key, expect + ", got " + v->dump());
  }
  std::vector<double> out;
  for (const auto& e : *v) {
    if (!e.is_number()) FailField(context_, key, expect + ", got " + v->dump());
    const double value = e.get<double>();
    if (!std::isfinite(value) || value < lo || value > hi) {
      FailField(context_, key, expect + "; element " + Num2Str(value) + " is out of range");
    }
    out.push_back(value);
  }
  x = std::move(out);
}

void FieldReader::Finish() const {
  if (!j_.is_object()) return;
  const std::set<std::string> known(accepted_.begin(), accepted_.end());
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (known.count(it.key()) == 0) {
      std::string list;
      for (const auto& k : accepted_) list += (list.empty() ? "" : ", ") + k;
      throw core::InputError(context_ + ": unknown key '" + it.key() + "'; accepted keys: " + list);
    }
  }
}

}  // namespace hvt::scenes::internal
