/// \file
/// fastfrenet._core: FastFrenet's C++ kernel and planner for Python (nanobind). fastfrenet.InvalidInput, a
/// ValueError, carries the C++ message of every bad input.
#include <nanobind/nanobind.h>

#include "bindings.hpp"
#include "fastfrenet/kernels/errors.hpp"

NB_MODULE(_core, m) {
  m.doc() = "FastFrenet: data-parallel sampling-based Frenet motion planning (C++ core).";
  nanobind::exception<fastfrenet::InvalidInput>(m, "InvalidInput", PyExc_ValueError);
  fastfrenet::python::bind_kernel(m);
  fastfrenet::python::bind_planner(m);
}
