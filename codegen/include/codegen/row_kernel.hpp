// Row kernels: operations on row-major matrices whose every step is a whole row, processed
// sixteen columns at a time in four vector registers (left-looking: each target row is loaded
// and stored once per column block, each term is one broadcast and four multiply-adds). The
// composites' mass-matrix solves and contact projections are emitted as row kernels.
#pragma once

#include <string>
#include <vector>

namespace codegen {

// The vector type, loads and stores the row kernels use (emitted once, before them).
extern const char* const kRowKernelPrelude;

struct RowTerm {
  std::string factor, source;
};
// target = init_factor * init_source (or zero) op sum factor * source
struct RowStatement {
  std::string target, init_source, init_factor, op;
  std::vector<RowTerm> terms;
  // Emitted together with the next statement, which may use this target: each source row the
  // two share is loaded once for both (the solves are bound by loads, not multiply-adds), and
  // this target reaches the next one from registers.
  bool with_next = false;
};

// "matrix + index * COLS": a row of a row-major matrix with COLS columns.
std::string matrix_row(const char* matrix, int index);

// template <int COLS, extra_template> void name(params): the statements in order, for each
// block of sixteen columns; offsets declares the statements' row pointers at column col.
std::string row_kernel(const std::string& name, const std::string& extra_template, const std::string& params,
                       const std::string& offsets, std::vector<RowStatement> statements);

}  // namespace codegen
