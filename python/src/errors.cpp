// C++ errors as Python exceptions: munsat::InputError -> munsat.InputError (a ValueError with
// .key, .value, .allowed), munsat::FileFormatError -> munsat.FileFormatError (an InputError with
// .file, .where, .problem), munsat::IoError (a failed write) -> OSError, munsat::RunFailure (the
// solver or the DEM's health check failed) -> munsat.RunFailure (a RuntimeError). Other
// std::exception types become RuntimeError (pybind11's default).
#include <Python.h>

#include "common/exit_status.hpp"
#include "common/input_error.hpp"
#include "python/src/bindings.hpp"

namespace munsat::python {

namespace {

void raise(const char* class_name, const char* message, const py::dict& attributes) {
  // The classes live in munsat/_errors.py (imported by munsat/__init__.py before this module).
  py::object cls = py::module_::import("munsat._errors").attr(class_name);
  py::object exc = cls(message, **attributes);
  PyErr_SetObject(cls.ptr(), exc.ptr());
}

}  // namespace

void register_errors(py::module_&) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      raise("InputError", e.what(), py::dict(py::arg("key") = e.key(), py::arg("value") = e.value(),
                                             py::arg("allowed") = e.allowed()));
    } catch (const FileFormatError& e) {
      raise("FileFormatError", e.what(), py::dict(py::arg("file") = e.file(), py::arg("where") = e.where(),
                                                  py::arg("problem") = e.problem()));
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const RunFailure& e) {
      raise("RunFailure", e.what(), py::dict());
    }
  });
}

}  // namespace munsat::python
