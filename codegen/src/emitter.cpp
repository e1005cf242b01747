#include "codegen/emitter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace codegen {
namespace {

using sym::Node;
using sym::Op;

std::string literal(double x) {
  std::string s = fmt::format("{:.17g}", x);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

class Printer {
 public:
  Printer(const sym::Graph& g, const StraightLineFunction& fn, const std::vector<std::int64_t>& slot,
          const std::vector<std::uint32_t>& part_of)
      : g_(g), fn_(fn), slot_(slot), part_of_(part_of) {}

  // How an operand is spelled in part `part`: literals and inputs inline, values of this part
  // by their temporary, values of an earlier part from the crossing buffer.
  std::string ref(std::uint32_t id, std::uint32_t part) const {
    const Node& n = g_.node(id);
    if (n.op == Op::Const) return n.value < 0 ? "(" + literal(n.value) + ")" : literal(n.value);
    if (n.op == Op::Input) return fmt::format("{}[{}]", fn_.inputs.at(n.array).name, n.index);
    if (part_of_[id] != part) return fmt::format("w[{}]", slot_[id]);
    return fmt::format("t{}", id);
  }

  std::string expression(std::uint32_t id, std::uint32_t part) const {
    const Node& n = g_.node(id);
    auto r = [&](std::uint32_t operand) { return ref(operand, part); };
    switch (n.op) {
      case Op::Add: return r(n.a) + " + " + r(n.b);
      case Op::Sub: return r(n.a) + " - " + r(n.b);
      case Op::Mul: return r(n.a) + " * " + r(n.b);
      case Op::Div: return r(n.a) + " / " + r(n.b);
      case Op::Neg: return "-" + r(n.a);
      case Op::Sin: return "std::sin(" + r(n.a) + ")";
      case Op::Cos: return "std::cos(" + r(n.a) + ")";
      case Op::Sqrt: return "std::sqrt(" + r(n.a) + ")";
      default: throw std::logic_error("not an operation");
    }
  }

 private:
  const sym::Graph& g_;
  const StraightLineFunction& fn_;
  const std::vector<std::int64_t>& slot_;
  const std::vector<std::uint32_t>& part_of_;
};

}  // namespace

EmittedFunction emit_function(const sym::Graph& graph, const StraightLineFunction& fn, std::size_t chunk_operations) {
  // Mark what the outputs need; ids are topological because operands exist before their users.
  std::vector<char> needed(graph.size(), 0);
  std::vector<std::uint32_t> stack;
  for (const auto& out : fn.values)
    for (const auto& s : out) stack.push_back(s.id());
  while (!stack.empty()) {
    const std::uint32_t id = stack.back();
    stack.pop_back();
    if (needed[id]) continue;
    needed[id] = 1;
    const Node& n = graph.node(id);
    if (n.op == Op::Const || n.op == Op::Input) continue;
    stack.push_back(n.a);
    if (n.op == Op::Add || n.op == Op::Sub || n.op == Op::Mul || n.op == Op::Div) stack.push_back(n.b);
  }
  std::vector<std::uint32_t> ops;
  for (std::uint32_t id = 0; id < graph.size(); ++id)
    if (needed[id] && graph.node(id).op != Op::Const && graph.node(id).op != Op::Input) ops.push_back(id);

  // Parts of at most chunk_operations; values crossing parts go through w[].
  const std::size_t parts = std::max<std::size_t>(1, (ops.size() + chunk_operations - 1) / chunk_operations);
  std::vector<std::uint32_t> part_of(graph.size(), 0);
  for (std::size_t i = 0; i < ops.size(); ++i) part_of[ops[i]] = static_cast<std::uint32_t>(i * parts / ops.size());
  std::vector<std::int64_t> slot(graph.size(), -1);
  std::size_t slots = 0;
  auto spill_if_crossing = [&](std::uint32_t user_part, std::uint32_t operand) {
    const Op op = graph.node(operand).op;
    if (op != Op::Const && op != Op::Input && part_of[operand] != user_part && slot[operand] < 0)
      slot[operand] = static_cast<std::int64_t>(slots++);
  };
  for (std::uint32_t id : ops) {
    const Node& n = graph.node(id);
    spill_if_crossing(part_of[id], n.a);
    if (n.op == Op::Add || n.op == Op::Sub || n.op == Op::Mul || n.op == Op::Div) spill_if_crossing(part_of[id], n.b);
  }

  std::string params, args;
  for (const auto& in : fn.inputs) {
    params += fmt::format("{}[[maybe_unused]] const double* __restrict {}", params.empty() ? "" : ", ", in.name);
    args += (args.empty() ? "" : ", ") + in.name;
  }
  for (const auto& out : fn.outputs) {
    params += fmt::format("{}[[maybe_unused]] double* __restrict {}", params.empty() ? "" : ", ", out.name);
    args += (args.empty() ? "" : ", ") + out.name;
  }

  const Printer printer(graph, fn, slot, part_of);
  std::vector<std::string> bodies(parts);
  for (std::uint32_t id : ops) {
    std::string& body = bodies[part_of[id]];
    body += fmt::format("  const double t{} = {};\n", id, printer.expression(id, part_of[id]));
    if (parts > 1 && slot[id] >= 0) body += fmt::format("  w[{}] = t{};\n", slot[id], id);
  }
  // Outputs that are mostly structural zeros (Jacobians, derivatives) are cleared in one
  // vectorised fill, then only their non-zero entries are written.
  std::string main_body;
  for (std::size_t o = 0; o < fn.outputs.size(); ++o) {
    std::size_t zeros = 0;
    for (const auto& value : fn.values[o]) zeros += graph.is_const(value.id(), 0.0) ? 1 : 0;
    const bool fill = zeros >= 16 && 2 * zeros >= fn.values[o].size();
    if (fill) main_body += fmt::format("  std::fill_n({}, {}, 0.0);\n", fn.outputs[o].name, fn.values[o].size());
    for (std::size_t i = 0; i < fn.values[o].size(); ++i) {
      const std::uint32_t id = fn.values[o][i].id();
      if (fill && graph.is_const(id, 0.0)) continue;
      const Op op = graph.node(id).op;
      const bool leaf = op == Op::Const || op == Op::Input;
      (leaf ? main_body : bodies[part_of[id]]) +=
          fmt::format("  {}[{}] = {};\n", fn.outputs[o].name, i, printer.ref(id, leaf ? 0 : part_of[id]));
    }
  }

  const std::string header = fmt::format("// {} ({} operations{})\n", fn.doc, ops.size(),
                                         parts > 1 ? fmt::format(", in {} parts", parts) : "");
  EmittedFunction out;
  out.operations = ops.size();
  if (parts == 1) {
    out.pieces.push_back(
        {ops.size(), header + fmt::format("void {}({}) {{\n{}{}}}\n", fn.name, params, main_body, bodies[0])});
    return out;
  }
  std::string declarations, calls;
  for (std::size_t p = 0; p < parts; ++p) {
    const std::string part = fmt::format("void {}_part{}({}, double* __restrict w)", fn.name, p, params);
    out.pieces.push_back({ops.size() / parts, fmt::format("{} {{\n{}}}\n", part, bodies[p])});
    declarations += part + ";\n";
    calls += fmt::format("  {}_part{}({}, w);\n", fn.name, p, args);
  }
  out.pieces.push_back({0, declarations + header + fmt::format("void {}({}) {{\n  double w[{}];\n", fn.name, params,
                                                                slots) + main_body + calls + "}\n"});
  return out;
}

}  // namespace codegen
