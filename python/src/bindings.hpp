#pragma once
/// \file
/// The parts of the fastfrenet._core module, one function per area.
#include <nanobind/nanobind.h>

#include <string>

#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::python {
/// Reference path, curvilinear frame, sampling, evaluation, batch results (kernel_bindings.cpp).
void bind_kernel(nanobind::module_& m);
/// Scenarios, configuration, closed-loop simulation with Python callables (planner_bindings.cpp).
void bind_planner(nanobind::module_& m);
/// "float"/"double" and "best"/"scalar"/"avx2"/"avx512" -> a backend this CPU runs (InvalidInput otherwise).
kernels::Backend backend_of(const std::string& precision, const std::string& isa);
}  // namespace fastfrenet::python
