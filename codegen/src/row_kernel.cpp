#include "codegen/row_kernel.hpp"

#include <fmt/format.h>

#include <array>
#include <map>

namespace codegen {
namespace {

// A column block is four vectors: vectors(row) loads them, registers(c) names c0..c3.
using Block = std::array<std::string, 4>;
Block vectors(const std::string& row) {
  Block v;
  for (int b = 0; b < 4; ++b) v[b] = fmt::format("load4({} + {})", row, 4 * b);
  return v;
}
Block registers(char c) {
  Block v;
  for (int b = 0; b < 4; ++b) v[b] = fmt::format("{}{}", c, b);
  return v;
}

std::string init_code(const RowStatement& st, char reg) {
  const Block init = vectors(st.init_source);
  std::string k;
  for (int b = 0; b < 4; ++b) {
    const std::string value = st.init_factor.empty() ? init[b] : st.init_factor + " * " + init[b];
    k += fmt::format("    {}{} = {};\n", reg, b, st.init_source.empty() ? "v4{}" : value);
  }
  return k;
}
std::string update_code(char reg, const std::string& op, const std::string& factor, const Block& operand) {
  std::string k;
  for (int b = 0; b < 4; ++b) k += fmt::format("    {}{} {} {} * {};\n", reg, b, op, factor, operand[b]);
  return k;
}
std::string store_code(const RowStatement& st, char reg) {
  std::string k;
  for (int b = 0; b < 4; ++b) k += fmt::format("    store4({} + {}, {}{});\n", st.target, 4 * b, reg, b);
  return k;
}
const RowTerm* find_source(const RowStatement& st, const std::string& source) {
  for (const RowTerm& t : st.terms)
    if (t.source == source) return &t;
  return nullptr;
}

// One statement (registers r), or a pair whose second statement (registers p) may use the
// first's target: sources they share are loaded once into s for both.
std::string statement_code(const RowStatement& a, const RowStatement* b) {
  std::string k = init_code(a, 'r');
  if (b == nullptr) {
    for (const RowTerm& t : a.terms) k += update_code('r', a.op, t.factor, vectors(t.source));
    return k + store_code(a, 'r');
  }
  k += init_code(*b, 'p');
  for (const RowTerm& t : b->terms) {
    if (t.source == a.target) continue;
    const Block loaded = vectors(t.source);
    for (int i = 0; i < 4; ++i) k += fmt::format("    s{} = {};\n", i, loaded[i]);
    k += update_code('p', b->op, t.factor, registers('s'));
    if (const RowTerm* ta = find_source(a, t.source)) k += update_code('r', a.op, ta->factor, registers('s'));
  }
  for (const RowTerm& t : a.terms)
    if (find_source(*b, t.source) == nullptr) k += update_code('r', a.op, t.factor, vectors(t.source));
  k += store_code(a, 'r');
  if (const RowTerm* tb = find_source(*b, a.target)) k += update_code('p', b->op, tb->factor, registers('r'));
  return k + store_code(*b, 'p');
}

}  // namespace

const char* const kRowKernelPrelude =
    "using v4 = double __attribute__((vector_size(32)));\n"
    "[[gnu::always_inline]] inline v4 load4(const double* p) { v4 r; __builtin_memcpy(&r, p, sizeof r); return r; }\n"
    "[[gnu::always_inline]] inline void store4(double* p, v4 x) { __builtin_memcpy(p, &x, sizeof x); }\n\n";

std::string matrix_row(const char* matrix, int index) { return fmt::format("{} + {} * COLS", matrix, index); }

// Factors that are expressions (quotients, not plain loads) are evaluated once, before the
// column loop, into f[]: a division per column block would cost more than the block's FMAs.
std::string row_kernel(const std::string& name, const std::string& extra_template, const std::string& params,
                       const std::string& offsets, std::vector<RowStatement> statements) {
  std::string hoisted;
  std::map<std::string, std::string> slot;
  auto hoist = [&](std::string& factor) {
    if (factor.empty() || factor.front() != '(') return;
    auto [it, inserted] = slot.try_emplace(factor, fmt::format("f[{}]", slot.size()));
    if (inserted) hoisted += fmt::format("  {} = {};\n", it->second, factor);
    factor = it->second;
  };
  for (RowStatement& st : statements) {
    hoist(st.init_factor);
    for (RowTerm& t : st.terms) hoist(t.factor);
  }
  std::string k = fmt::format("template <int COLS{}>\n[[gnu::noinline]] void {}({}) {{\n",
                              extra_template.empty() ? "" : ", " + extra_template, name, params);
  k += "  static_assert(COLS % 16 == 0, \"rows are processed sixteen columns at a time\");\n";
  if (!slot.empty()) k += fmt::format("  double f[{}];\n", slot.size()) + hoisted;
  k += "  for (int col = 0; col < COLS; col += 16) {\n" + offsets;
  k += "    [[maybe_unused]] v4 r0, r1, r2, r3, p0, p1, p2, p3, s0, s1, s2, s3;\n";
  for (std::size_t i = 0; i < statements.size(); ++i) {
    const bool pair = statements[i].with_next && i + 1 < statements.size();
    k += statement_code(statements[i], pair ? &statements[i + 1] : nullptr);
    i += pair ? 1 : 0;
  }
  return k + "  }\n}\n\n";
}

}  // namespace codegen
