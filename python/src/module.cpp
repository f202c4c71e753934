// munsat._core: the compiled part of the Python module munsat (python/munsat/__init__.py is the
// public interface: broadcasting, scalars, documentation).
#include "python/src/bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "munsat's compiled core; use the package munsat";
  m.attr("__version__") = MUNSAT_VERSION;
  munsat::python::register_errors(m);
  munsat::python::register_bridges(m);
  munsat::python::register_tables(m);
  munsat::python::register_runs(m);
}
