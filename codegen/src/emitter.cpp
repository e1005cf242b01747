#include "codegen/emitter.hpp"

#include <fmt/format.h>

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
  Printer(const sym::Graph& g, const StraightLineFunction& fn) : g_(g), fn_(fn) {}

  // How an operand is spelled: literals and inputs inline, everything else by its temporary.
  std::string ref(std::uint32_t id) const {
    const Node& n = g_.node(id);
    if (n.op == Op::Const) return n.value < 0 ? "(" + literal(n.value) + ")" : literal(n.value);
    if (n.op == Op::Input) return fmt::format("{}[{}]", fn_.inputs.at(n.array).name, n.index);
    return fmt::format("t{}", id);
  }

  std::string expression(std::uint32_t id) const {
    const Node& n = g_.node(id);
    switch (n.op) {
      case Op::Add: return ref(n.a) + " + " + ref(n.b);
      case Op::Sub: return ref(n.a) + " - " + ref(n.b);
      case Op::Mul: return ref(n.a) + " * " + ref(n.b);
      case Op::Div: return ref(n.a) + " / " + ref(n.b);
      case Op::Neg: return "-" + ref(n.a);
      case Op::Sin: return "std::sin(" + ref(n.a) + ")";
      case Op::Cos: return "std::cos(" + ref(n.a) + ")";
      case Op::Sqrt: return "std::sqrt(" + ref(n.a) + ")";
      default: throw std::logic_error("not an operation");
    }
  }

 private:
  const sym::Graph& g_;
  const StraightLineFunction& fn_;
};

}  // namespace

std::string emit_function(const sym::Graph& graph, const StraightLineFunction& fn, EmitStats* stats) {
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

  const Printer printer(graph, fn);
  std::string body;
  std::size_t operations = 0;
  for (std::uint32_t id = 0; id < graph.size(); ++id) {
    const Op op = graph.node(id).op;
    if (!needed[id] || op == Op::Const || op == Op::Input) continue;
    body += fmt::format("  const double t{} = {};\n", id, printer.expression(id));
    ++operations;
  }
  for (std::size_t o = 0; o < fn.outputs.size(); ++o)
    for (std::size_t i = 0; i < fn.values[o].size(); ++i)
      body += fmt::format("  {}[{}] = {};\n", fn.outputs[o].name, i, printer.ref(fn.values[o][i].id()));
  if (stats != nullptr) stats->operations = operations;

  std::string params;
  for (const auto& in : fn.inputs) params += fmt::format("{}[[maybe_unused]] const double* __restrict {}", params.empty() ? "" : ", ", in.name);
  for (const auto& out : fn.outputs) params += fmt::format("{}double* __restrict {}", params.empty() ? "" : ", ", out.name);
  return fmt::format("// {} ({} operations)\nvoid {}({}) {{\n{}}}\n", fn.doc, operations, fn.name, params, body);
}

}  // namespace codegen
