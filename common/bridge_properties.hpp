#pragma once
// Everything known about one liquid bridge, dimensionless (scaling.hpp). The same record is
// produced by the direct solve (tablegen) and by the table lookup (common), and printed as the
// JSON object of `munsat-tablegen solve|rupture|query`.
#include <nlohmann/json.hpp>

namespace munsat {

// A tensor a e(x)e + b (delta - e(x)e) about the bridge axis e (Eq. 4 tensors are all of this form).
struct AxialTensor {
  double axial = 0.0;
  double transverse = 0.0;
};

struct BridgeProperties {
  double r = 1.0;                // R2/R1 >= 1
  double theta_deg = 0.0;        // contact angle (deg)
  double ustar = 0.0;            // u_c R2 / gamma
  double gap = 0.0;              // D / R2
  double delta1_deg = 0.0;       // filling angle on the smaller sphere (deg)
  double delta2_deg = 0.0;       // filling angle on the larger sphere (deg)
  double volume = 0.0;           // V / R2^3
  double force = 0.0;            // F / (2 pi gamma R2), attractive positive
  double energy = 0.0;           // grand potential E* = A + u* V* - cos(theta) S_sw, / (gamma R2^2)
  double area = 0.0;             // liquid-gas area / R2^2
  double neck_radius = 0.0;      // / R2 (smallest meridian radius; at an end when psi does not cross 0)
  double rupture_gap = 0.0;      // d_rupt / R2 of this (r, theta, u*) family
  AxialTensor mu_Vw;             // / R2^3
  AxialTensor mu_Ssw;            // / R2^3
  AxialTensor mu_Saw;            // / R2^2
  AxialTensor mu_Gamma;          // / R2^2
  double identity_residual = 0.0;  // |u*(mu_Vw+mu_Ssw)+(mu_Saw+mu_Gamma) - [2 pi F* (1/r+1+d*), 0]| / (2 pi F* |l*|)
};

inline void to_json(nlohmann::json& j, const AxialTensor& t) { j = nlohmann::json::array({t.axial, t.transverse}); }
inline void from_json(const nlohmann::json& j, AxialTensor& t) {
  t.axial = j.at(0).get<double>();
  t.transverse = j.at(1).get<double>();
}

// Every field with its JSON key, in declaration order: f(key, double) or f(key, AxialTensor).
// The one list of keys: the JSON below and the Python module's dicts are both made from it.
template <class Properties, class F>
void for_each_field(Properties& p, F&& f) {
  f("r", p.r);
  f("theta_deg", p.theta_deg);
  f("ustar", p.ustar);
  f("gap", p.gap);
  f("delta1_deg", p.delta1_deg);
  f("delta2_deg", p.delta2_deg);
  f("volume", p.volume);
  f("force", p.force);
  f("energy", p.energy);
  f("area", p.area);
  f("neck_radius", p.neck_radius);
  f("rupture_gap", p.rupture_gap);
  f("mu_Vw", p.mu_Vw);
  f("mu_Ssw", p.mu_Ssw);
  f("mu_Saw", p.mu_Saw);
  f("mu_Gamma", p.mu_Gamma);
  f("identity_residual", p.identity_residual);
}

inline void to_json(nlohmann::json& j, const BridgeProperties& p) {
  j = nlohmann::json::object();
  for_each_field(p, [&j](const char* key, const auto& value) { j[key] = value; });
}
inline void from_json(const nlohmann::json& j, BridgeProperties& p) {
  for_each_field(p, [&j](const char* key, auto& value) { j.at(key).get_to(value); });
}

}  // namespace munsat
