#include "common/interpolation.hpp"

#include "common/input_error.hpp"

namespace munsat::interp {

Method parse_method(const std::string& name) {
  if (name == "linear") return Method::kLinear;
  if (name == "cubic") return Method::kCubic;
  throw InputError("method", name, "one of: linear, cubic");
}

const char* method_name(Method m) { return m == Method::kLinear ? "linear" : "cubic"; }

}  // namespace munsat::interp
