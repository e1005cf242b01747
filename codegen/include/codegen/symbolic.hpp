// Symbolic scalar for the generator: running a templated algorithm with Sym records
// a hash-consed expression graph (common subexpressions shared), folding constants and
// the zeros and ones that the robot's structure produces, so that emitted code is
// straight-line and touches only the non-zero entries.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace codegen::sym {

enum class Op : std::uint8_t { Const, Input, Add, Sub, Mul, Div, Neg, Sin, Cos, Sqrt };

struct Node {
  Op op;
  std::uint32_t a = 0, b = 0;   // operands (node ids)
  double value = 0.0;           // Const: the value
  std::uint32_t array = 0;      // Input: which input array
  std::uint32_t index = 0;      // Input: element in it
};

class Graph {
 public:
  std::uint32_t constant(double value);
  std::uint32_t input(std::uint32_t array, std::uint32_t index);
  std::uint32_t unary(Op op, std::uint32_t a);
  std::uint32_t binary(Op op, std::uint32_t a, std::uint32_t b);

  const Node& node(std::uint32_t id) const { return nodes_[id]; }
  std::size_t size() const { return nodes_.size(); }
  bool is_const(std::uint32_t id, double value) const {
    return nodes_[id].op == Op::Const && nodes_[id].value == value;
  }

 private:
  struct Key {
    Op op;
    std::uint32_t a, b;
    std::uint64_t bits;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  std::uint32_t intern(const Key& key, const Node& node);

  std::vector<Node> nodes_;
  std::unordered_map<Key, std::uint32_t, KeyHash> table_;
};

// The graph that Sym operations record into; set by a GraphScope for the current thread.
Graph& current_graph();

class GraphScope {
 public:
  explicit GraphScope(Graph& graph);
  ~GraphScope();
  GraphScope(const GraphScope&) = delete;
  GraphScope& operator=(const GraphScope&) = delete;

 private:
  Graph* previous_;
};

class Sym {
 public:
  Sym() : id_(current_graph().constant(0.0)) {}
  Sym(double value) : id_(current_graph().constant(value)) {}  // NOLINT: constants mix freely
  static Sym from_id(std::uint32_t id) {
    Sym s(0.0);
    s.id_ = id;
    return s;
  }
  static Sym input(std::uint32_t array, std::uint32_t index) {
    return from_id(current_graph().input(array, index));
  }
  std::uint32_t id() const { return id_; }
  bool is_zero() const { return current_graph().is_const(id_, 0.0); }

  Sym& operator+=(const Sym& o) { return *this = *this + o; }
  Sym& operator-=(const Sym& o) { return *this = *this - o; }
  Sym& operator*=(const Sym& o) { return *this = *this * o; }
  Sym& operator/=(const Sym& o) { return *this = *this / o; }

  friend Sym operator+(const Sym& a, const Sym& b) { return bin(Op::Add, a, b); }
  friend Sym operator-(const Sym& a, const Sym& b) { return bin(Op::Sub, a, b); }
  friend Sym operator*(const Sym& a, const Sym& b) { return bin(Op::Mul, a, b); }
  friend Sym operator/(const Sym& a, const Sym& b) { return bin(Op::Div, a, b); }
  friend Sym operator-(const Sym& a) { return from_id(current_graph().unary(Op::Neg, a.id_)); }
  friend Sym sin(const Sym& a) { return from_id(current_graph().unary(Op::Sin, a.id_)); }
  friend Sym cos(const Sym& a) { return from_id(current_graph().unary(Op::Cos, a.id_)); }
  friend Sym sqrt(const Sym& a) { return from_id(current_graph().unary(Op::Sqrt, a.id_)); }

 private:
  static Sym bin(Op op, const Sym& a, const Sym& b) {
    return from_id(current_graph().binary(op, a.id_, b.id_));
  }
  std::uint32_t id_;
};

}  // namespace codegen::sym
