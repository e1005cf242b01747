// Turns a recorded expression graph into one straight-line C++ function.
#pragma once

#include <string>
#include <vector>

#include "codegen/symbolic.hpp"

namespace codegen {

struct ArrayParam {
  std::string name;
  int size = 0;
};

// A kernel's interface: `void name(const double* inputs..., double* outputs...)`.
struct KernelSignature {
  std::string name;
  std::string doc;  // one comment line above the definition
  std::vector<ArrayParam> inputs;
  std::vector<ArrayParam> outputs;
};

// A kernel as recorded: inputs are Sym::input(array, index) with array = position in `inputs`.
struct StraightLineFunction : KernelSignature {
  std::vector<std::vector<sym::Sym>> values;  // one vector per output, of that output's size
};

// The definition as pieces that may go to different source files: long functions are cut
// into parts (compilers' optimisation time grows faster than linearly with a function's
// length); the last piece calls the parts in sequence and declares them.
struct EmittedFunction {
  struct Piece {
    std::size_t operations;
    std::string text;
  };
  std::vector<Piece> pieces;
  std::size_t operations = 0;  // arithmetic and transcendental nodes emitted, all pieces
};

inline constexpr std::size_t kDefaultChunkOperations = 4000;

// C++ definition `void name(const double* in..., double* out...)` using only the nodes the
// outputs need, each once, in creation (hence dependency) order.
EmittedFunction emit_function(const sym::Graph& graph, const StraightLineFunction& fn,
                              std::size_t chunk_operations = kDefaultChunkOperations);

// Records `fn.values` by calling record(inputs) inside a fresh graph scope.
template <class Record>
EmittedFunction record_and_emit(StraightLineFunction fn, Record&& record) {
  sym::Graph graph;
  sym::GraphScope scope(graph);
  std::vector<std::vector<sym::Sym>> inputs;
  for (std::size_t a = 0; a < fn.inputs.size(); ++a) {
    inputs.emplace_back();
    for (int i = 0; i < fn.inputs[a].size; ++i)
      inputs.back().push_back(sym::Sym::input(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(i)));
  }
  fn.values.clear();
  for (const auto& out : fn.outputs) fn.values.emplace_back(static_cast<std::size_t>(out.size), sym::Sym(0.0));
  record(inputs, fn.values);
  return emit_function(graph, fn);
}

}  // namespace codegen
