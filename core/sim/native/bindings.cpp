// pybind11 bindings for the native hydrodynamics / dynamics (filled in by the dynamics work).
#include <pybind11/pybind11.h>
PYBIND11_MODULE(_native, m) { m.doc() = "auvfleet native simulator"; }
