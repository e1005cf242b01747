// Small dense symmetric solves over any scalar (contact-space matrices, at most a few dozen rows).
#pragma once

#include <vector>

namespace codegen {

// In place A = L D L^T (column-major n x n, lower triangle used): D on the diagonal, L below.
template <class S>
void dense_ldlt(int n, S* A) {
  auto a = [&](int r, int c) -> S& { return A[r + n * c]; };
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < j; ++k) a(j, j) = a(j, j) - a(j, k) * a(j, k) * a(k, k);
    for (int i = j + 1; i < n; ++i) {
      for (int k = 0; k < j; ++k) a(i, j) = a(i, j) - a(i, k) * a(j, k) * a(k, k);
      a(i, j) = a(i, j) / a(j, j);
    }
  }
}

// x <- A^{-1} x with the factors of dense_ldlt.
template <class S>
void dense_ldlt_solve(int n, const S* F, S* x) {
  auto f = [&](int r, int c) { return F[r + n * c]; };
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < i; ++k) x[i] = x[i] - f(i, k) * x[k];
  for (int i = 0; i < n; ++i) x[i] = x[i] / f(i, i);
  for (int i = n - 1; i >= 0; --i)
    for (int k = i + 1; k < n; ++k) x[i] = x[i] - f(k, i) * x[k];
}

}  // namespace codegen
