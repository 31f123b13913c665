#pragma once
/// \file
/// numpy at the boundary: checked inputs (shape, dtype, finite values: fastfrenet::InvalidInput, which Python sees as
/// fastfrenet.InvalidInput, a ValueError), read-only views of C++ columns that keep their owner alive, and arrays
/// that own a copy where the C++ data does not outlive the call.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::python {

namespace nb = nanobind;

/// A C-contiguous float64 matrix of `cols` columns (cols = 0: a vector), every value finite. The span aliases the
/// caller's array (no copy); it lives as long as the argument.
inline std::span<const double> checked_matrix(const nb::ndarray<nb::ro>& a, std::size_t cols, const char* name,
                                              std::size_t* rows = nullptr) {
  const std::string n(name);
  if (a.device_type() != nb::device::cpu::value) throw InvalidInput(n + " must be a CPU (numpy) array");
  if (a.dtype() != nb::dtype<double>())
    throw InvalidInput(n + " must have dtype float64 (convert with numpy.asarray(..., dtype=float))");
  const std::size_t want_ndim = cols == 0 ? 1 : 2;
  if (a.ndim() != want_ndim)
    throw InvalidInput(n + " must be " + (cols == 0 ? std::string("1-dimensional") : "an (N, " + std::to_string(cols) + ") array") +
                       ", got " + std::to_string(a.ndim()) + " dimensions");
  if (cols != 0 && a.shape(1) != cols)
    throw InvalidInput(n + " must have " + std::to_string(cols) + " columns, got " + std::to_string(a.shape(1)));
  const std::size_t r = a.shape(0);
  const bool contiguous = cols == 0 ? (r <= 1 || a.stride(0) == 1)
                                    : ((r <= 1 || a.stride(0) == static_cast<std::int64_t>(cols)) && a.stride(1) == 1);
  if (r > 0 && !contiguous) throw InvalidInput(n + " must be C-contiguous (numpy.ascontiguousarray)");
  const std::span<const double> v(static_cast<const double*>(a.data()), r * (cols == 0 ? 1 : cols));
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InvalidInput(n + " must be finite, got " + std::to_string(v[i]) + " at row " +
                         std::to_string(cols == 0 ? i : i / cols));
  if (rows) *rows = r;
  return v;
}

template <class T>
using ReadOnly1D = nb::ndarray<nb::numpy, const T, nb::ndim<1>>;
template <class T>
using Owned1D = nb::ndarray<nb::numpy, T, nb::ndim<1>>;
template <class T>
using Owned2D = nb::ndarray<nb::numpy, T, nb::ndim<2>>;

/// A read-only numpy view of `n` values at `data`, keeping `owner` (the Python object that holds them) alive.
template <class T>
ReadOnly1D<T> view(const T* data, std::size_t n, nb::handle owner) {
  return ReadOnly1D<T>(data, {n}, owner);
}

/// A numpy array that owns `values` (moved to the heap, freed with the array).
template <class T>
Owned1D<T> owned(std::vector<T>&& values) {
  auto* heap = new std::vector<T>(std::move(values));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return Owned1D<T>(heap->data(), {heap->size()}, owner);
}

/// The same as a rows x cols matrix (row-major).
template <class T>
Owned2D<T> owned(std::vector<T>&& values, std::size_t rows, std::size_t cols) {
  auto* heap = new std::vector<T>(std::move(values));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return Owned2D<T>(heap->data(), {rows, cols}, owner);
}

}  // namespace fastfrenet::python
