#pragma once
// Scene parameters of the contact sub-models. Each sub-model lists the [material] keys it reads
// (ParamSpec: key, default, allowed range and its wording); the scene parser reads exactly the keys
// of the selected sub-models (runtime/scene.cpp), so a key that the chosen laws do not use is an
// "unknown key" error. The values reach the sub-models as MaterialValues.
#include <map>
#include <stdexcept>
#include <string>

namespace munsat::runtime {

struct ParamSpec {
  const char* key;      // under [material]
  double default_value;
  double lo, hi;        // allowed range
  bool lo_inclusive, hi_inclusive;
  const char* allowed;  // the range in words, with the unit (error messages, runtime/README.md)
};

// The [material] values the sub-models read, by key (material properties shared by several laws,
// such as young and friction_deg, and the keys of the selected laws' ParamSpec lists).
class MaterialValues {
 public:
  void set(const std::string& key, double v) { values_[key] = v; }
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  // The value of a key; a sub-model that was not selected may ask for a key the scene did not
  // read: it gets the ParamSpec default.
  double get(const ParamSpec& spec) const {
    const auto it = values_.find(spec.key);
    return it == values_.end() ? spec.default_value : it->second;
  }
  double get(const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end()) throw std::logic_error("material value '" + key + "' not set");
    return it->second;
  }
  bool operator==(const MaterialValues&) const = default;

 private:
  std::map<std::string, double> values_;
};

}  // namespace munsat::runtime
