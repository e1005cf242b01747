#include "codegen/symbolic.hpp"

#include <bit>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace codegen::sym {
namespace {
thread_local Graph* g_current = nullptr;

bool commutative(Op op) { return op == Op::Add || op == Op::Mul; }
}  // namespace

Graph& current_graph() {
  if (g_current == nullptr) throw std::logic_error("Sym used outside a GraphScope");
  return *g_current;
}

GraphScope::GraphScope(Graph& graph) : previous_(g_current) { g_current = &graph; }
GraphScope::~GraphScope() { g_current = previous_; }

std::size_t Graph::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = static_cast<std::uint64_t>(k.op) * 0x9E3779B97F4A7C15ull;
  h ^= (static_cast<std::uint64_t>(k.a) << 32 | k.b) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
  h ^= k.bits + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
  return static_cast<std::size_t>(h);
}

std::uint32_t Graph::intern(const Key& key, const Node& node) {
  auto [it, inserted] = table_.try_emplace(key, static_cast<std::uint32_t>(nodes_.size()));
  if (inserted) nodes_.push_back(node);
  return it->second;
}

std::uint32_t Graph::constant(double value) {
  if (value == 0.0) value = 0.0;  // -0 and +0 are one node
  return intern({Op::Const, 0, 0, std::bit_cast<std::uint64_t>(value)}, {Op::Const, 0, 0, value});
}

std::uint32_t Graph::input(std::uint32_t array, std::uint32_t index) {
  return intern({Op::Input, array, index, 0}, {Op::Input, 0, 0, 0.0, array, index});
}

std::uint32_t Graph::unary(Op op, std::uint32_t a) {
  const Node& na = nodes_[a];
  if (na.op == Op::Const) {
    switch (op) {
      case Op::Neg: return constant(-na.value);
      case Op::Sin: return constant(std::sin(na.value));
      case Op::Cos: return constant(std::cos(na.value));
      case Op::Sqrt: return constant(std::sqrt(na.value));
      default: break;
    }
  }
  if (op == Op::Neg && na.op == Op::Neg) return na.a;
  if (op == Op::Neg && na.op == Op::Sub) return binary(Op::Sub, na.b, na.a);
  return intern({op, a, 0, 0}, {op, a, 0});
}

std::uint32_t Graph::binary(Op op, std::uint32_t a, std::uint32_t b) {
  const Node na = nodes_[a];
  const Node nb = nodes_[b];
  if (na.op == Op::Const && nb.op == Op::Const) {
    switch (op) {
      case Op::Add: return constant(na.value + nb.value);
      case Op::Sub: return constant(na.value - nb.value);
      case Op::Mul: return constant(na.value * nb.value);
      case Op::Div: return constant(na.value / nb.value);
      default: break;
    }
  }
  const bool a0 = is_const(a, 0.0), b0 = is_const(b, 0.0);
  switch (op) {
    case Op::Add:
      if (a0) return b;
      if (b0) return a;
      if (nb.op == Op::Neg) return binary(Op::Sub, a, nb.a);
      if (na.op == Op::Neg) return binary(Op::Sub, b, na.a);
      break;
    case Op::Sub:
      if (b0) return a;
      if (a0) return unary(Op::Neg, b);
      if (a == b) return constant(0.0);
      if (nb.op == Op::Neg) return binary(Op::Add, a, nb.a);
      break;
    case Op::Mul:
      if (a0 || b0) return constant(0.0);
      if (is_const(a, 1.0)) return b;
      if (is_const(b, 1.0)) return a;
      if (is_const(a, -1.0)) return unary(Op::Neg, b);
      if (is_const(b, -1.0)) return unary(Op::Neg, a);
      // Pull signs out so that x*(-y) and (-x)*y share one product.
      if (na.op == Op::Neg && nb.op == Op::Neg) return binary(Op::Mul, na.a, nb.a);
      if (na.op == Op::Neg) return unary(Op::Neg, binary(Op::Mul, na.a, b));
      if (nb.op == Op::Neg) return unary(Op::Neg, binary(Op::Mul, a, nb.a));
      if (na.op == Op::Const && na.value < 0) return unary(Op::Neg, binary(Op::Mul, constant(-na.value), b));
      if (nb.op == Op::Const && nb.value < 0) return unary(Op::Neg, binary(Op::Mul, a, constant(-nb.value)));
      break;
    case Op::Div:
      if (a0) return constant(0.0);
      if (is_const(b, 1.0)) return a;
      if (na.op == Op::Neg) return unary(Op::Neg, binary(Op::Div, na.a, b));
      if (nb.op == Op::Neg) return unary(Op::Neg, binary(Op::Div, a, nb.a));
      break;
    default: break;
  }
  if (commutative(op) && a > b) std::swap(a, b);
  return intern({op, a, b, 0}, {op, a, b});
}

}  // namespace codegen::sym
