#pragma once
// The contact laws a scene can select, one list per sub-model kind. Adding a law: write its file
// (see contact_model.hpp for what it declares) and add it to its list here; the scene keys, the
// dispatch of the force pass and the checkpoint follow from the lists.
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "runtime/contact/choice.hpp"
#include "runtime/contact/contact_model.hpp"

namespace munsat::runtime {

template <class... Laws>
struct LawList {};

using NormalLaws = LawList<LinearNormal, HertzNormal>;             // material.normal
using TangentialLaws = LawList<LinearTangential, MindlinTangential>;  // material.tangential
using RollingLaws = LawList<NoRolling, EpsdRolling>;               // material.rolling

// One configured instance of every law of a list, and which of them the scene selected.
template <class List>
struct LawSet;

template <class... Laws>
struct LawSet<LawList<Laws...>> {
  std::tuple<Laws...> laws;
  int selected = 0;

  static std::vector<std::string> names() { return {Laws::name...}; }
  static std::string names_text() {
    std::string s;
    for (const auto& n : names()) s += (s.empty() ? "\"" : ", \"") + n + "\"";
    return s;
  }
  static int index_of(const std::string& name) {
    const auto n = names();
    for (std::size_t k = 0; k < n.size(); ++k)
      if (n[k] == name) return static_cast<int>(k);
    return -1;
  }
  static std::vector<ParamSpec> params_of(int index) {
    std::vector<ParamSpec> out;
    int k = 0;
    ((k++ == index ? (out.assign(Laws::params.begin(), Laws::params.end()), 0) : 0), ...);
    return out;
  }
  // Selects law `name` (one of names(); std::logic_error otherwise: the scene parser checks it)
  // and builds every law from the values.
  void configure(const std::string& name, const MaterialValues& m) {
    selected = index_of(name);
    if (selected < 0) throw std::logic_error("unknown contact law '" + name + "'");
    laws = std::tuple<Laws...>(Laws(m)...);
  }
  // f(law) for the selected law (static dispatch: one instantiation of f per law)
  template <class F>
  void visit(F&& f) const {
    int k = 0;
    ((k++ == selected ? (f(std::get<Laws>(laws)), 0) : 0), ...);
  }
  // f(law) for every law (e.g. a friction angle every tangential law holds)
  template <class F>
  void for_each(F&& f) {
    std::apply([&](auto&... l) { (f(l), ...); }, laws);
  }
};

struct ContactLaws {
  LawSet<NormalLaws> normal;
  LawSet<TangentialLaws> tangential;
  LawSet<RollingLaws> rolling;
  void configure(const ContactChoice& c, const MaterialValues& m) {
    normal.configure(c.normal, m);
    tangential.configure(c.tangential, m);
    rolling.configure(c.rolling, m);
  }
  // f(model) with the selected ContactModel<Normal, Tangential, Rolling, Capillary>
  template <class Capillary, class F>
  void visit(const Capillary& capillary, F&& f) const {
    normal.visit([&](const auto& n) {
      tangential.visit([&](const auto& t) {
        rolling.visit([&](const auto& r) {
          using M = ContactModel<std::decay_t<decltype(n)>, std::decay_t<decltype(t)>, std::decay_t<decltype(r)>,
                                 Capillary>;
          f(M{n, t, r, capillary});
        });
      });
    });
  }
};

}  // namespace munsat::runtime
