#include "codegen/library_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <sstream>

#include "codegen/algorithms/contact.hpp"
#include "codegen/composite_set.hpp"
#include "codegen/kernel_set.hpp"

namespace codegen {
namespace {

std::string parameters(const KernelSignature& s, bool definition = false) {
  const char* attribute = definition ? "[[maybe_unused]] " : "";
  std::string p;
  for (const auto& in : s.inputs) p += fmt::format("{}{}const double* {}", p.empty() ? "" : ", ", attribute, in.name);
  for (const auto& out : s.outputs) p += fmt::format("{}{}double* {}", p.empty() ? "" : ", ", attribute, out.name);
  return p;
}

std::string sizes_doc(const std::vector<ArrayParam>& params) {
  std::string d;
  for (const auto& a : params) d += fmt::format("{}{}[{}]", d.empty() ? "" : ", ", a.name, a.size);
  return d;
}

template <class F>
std::string join(const std::vector<ArrayParam>& params, F&& f) {
  std::string s;
  for (const auto& a : params) s += (s.empty() ? "" : ", ") + f(a);
  return s;
}

std::string table_entry(const KernelSignature& s) {
  std::string args;
  for (std::size_t i = 0; i < s.inputs.size(); ++i) args += fmt::format("{}i[{}]", args.empty() ? "" : ", ", i);
  for (std::size_t o = 0; o < s.outputs.size(); ++o) args += fmt::format("{}o[{}]", args.empty() ? "" : ", ", o);
  auto quoted = [](const ArrayParam& a) { return "\"" + a.name + "\""; };
  auto size = [](const ArrayParam& a) { return std::to_string(a.size); };
  return fmt::format(
      "    {{\"{0}\", {1}, {{{2}}}, {{{3}}}, {4}, {{{5}}}, {{{6}}},\n     [](const double* const* i, double* const* o) {{ {0}({7}); }}}},\n",
      s.name, s.inputs.size(), join(s.inputs, quoted), join(s.inputs, size), s.outputs.size(), join(s.outputs, quoted),
      join(s.outputs, size), args);
}

template <class T>
std::string array_literal(const std::vector<T>& values) {
  std::string s;
  for (const auto& v : values) s += fmt::format("{}{}", s.empty() ? "" : ", ", v);
  return s;
}

std::string banner(const Provenance& p) {
  return fmt::format(
      "// GENERATED FILE - DO NOT EDIT. Produced by robot_codegen {} from\n//   URDF    {} (fnv1a64 {})\n"
      "//   options {} (fnv1a64 {})\n// Regenerate with the build (or build/bin/robot_codegen --help).\n",
      kGeneratorVersion, p.urdf_path, p.urdf_hash, p.options_path, p.options_hash);
}

std::string header(const RobotModel& m, const Provenance& prov, const std::vector<KernelSignature>& sigs) {
  std::ostringstream h;
  h << banner(prov) << "#pragma once\n\n#include <array>\n#include <tuple>\n\n#include \"codegen/support/kernel_info.hpp\"\n\n";
  h << fmt::format("namespace robots::{} {{\n\n", m.name);
  h << fmt::format("inline constexpr const char* robot_name = \"{}\";\n", m.name);
  h << fmt::format("inline constexpr bool free_flyer = {};\n", m.free_flyer ? "true" : "false");
  h << fmt::format("inline constexpr int nq = {}, nv = {}, nj = {}, n_frames = {};\n", m.nq(), m.nv(), m.nj(),
                   m.frames.size());
  h << fmt::format("inline constexpr double total_mass = {:.17g};\n\n", m.total_mass());
  std::vector<std::string> names, frames;
  std::vector<double> lower, upper, vel, eff;
  std::vector<std::string> bounded;
  for (const Body& b : m.bodies) {
    names.push_back("\"" + b.joint_name + "\"");
    lower.push_back(b.lower), upper.push_back(b.upper), vel.push_back(b.velocity_limit), eff.push_back(b.effort_limit);
    bounded.push_back(b.bounded ? "true" : "false");
  }
  for (const Frame& f : m.frames) frames.push_back("\"" + f.name + "\"");
  h << "// Joints in coordinate order (q index = base coordinates + i, v index = base dofs + i).\n";
  h << fmt::format("inline constexpr std::array<const char*, nj> joint_names{{{{{}}}}};\n", array_literal(names));
  h << fmt::format("inline constexpr std::array<double, nj> joint_lower{{{{{}}}}};\n", array_literal(lower));
  h << fmt::format("inline constexpr std::array<double, nj> joint_upper{{{{{}}}}};\n", array_literal(upper));
  h << fmt::format("inline constexpr std::array<bool, nj> joint_bounded{{{{{}}}}};  // false: continuous\n",
                   array_literal(bounded));
  h << fmt::format("inline constexpr std::array<double, nj> velocity_limit{{{{{}}}}};\n", array_literal(vel));
  h << fmt::format("inline constexpr std::array<double, nj> effort_limit{{{{{}}}}};\n\n", array_literal(eff));
  h << "// Operational frames, indices into per-frame outputs.\n";
  h << fmt::format("inline constexpr std::array<const char*, n_frames> frame_names{{{{{}}}}};\n", array_literal(frames));
  h << "namespace frame {\n";
  for (std::size_t f = 0; f < m.frames.size(); ++f) h << fmt::format("inline constexpr int {} = {};\n", m.frames[f].name, f);
  h << "}  // namespace frame\n\n";
  h << "// Contact sets: constraint rows nc, reference size (6D: p then R col-major; 3D: p), and their frames.\n";
  h << "namespace contact_set {\n";
  for (const ContactSet& set : m.contact_sets) {
    std::vector<std::string> cf;
    for (int c : set.contacts)
      cf.push_back(fmt::format("{{\"{}\", {}, {}}}", m.contacts[c].name, m.contacts[c].frame, m.contacts[c].dim()));
    h << fmt::format("struct {0} {{\n  static constexpr const char* name = \"{0}\";\n"
                     "  static constexpr int nc = {1}, n_ref = {2}, n_contacts = {3};\n",
                     set.name, m.contact_dim(set), contact_reference_size(m, set), set.contacts.size());
    h << "  struct Member { const char* name; int frame; int dim; };\n";
    h << fmt::format("  static constexpr std::array<Member, n_contacts> contacts{{{{{}}}}};\n}};\n", array_literal(cf));
  }
  std::vector<std::string> set_names;
  for (const ContactSet& set : m.contact_sets) set_names.push_back(set.name);
  h << fmt::format("using all = std::tuple<{}>;\n", array_literal(set_names));
  h << "}  // namespace contact_set\n\n";
  h << "// Kernels: arrays are column-major; sizes in brackets.\n";
  for (const auto& s : sigs)
    h << fmt::format("// {}\n//   in: {}\n//   out: {}\nvoid {}({});\n", s.doc, sizes_doc(s.inputs), sizes_doc(s.outputs),
                     s.name, parameters(s));
  h << fmt::format("\nextern const std::array<codegen::support::KernelInfo, {}> kernel_table;\n\n", sigs.size());
  h << fmt::format("}}  // namespace robots::{}\n", m.name);
  return h.str();
}

}  // namespace

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t h = 0xcbf29ce484222325ull;
  char c;
  while (in.get(c)) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return fmt::format("{:016x}", h);
}

FileSet generate_library(const RobotModel& m, const Provenance& prov, int shards, LibraryStats* stats) {
  const std::string include = fmt::format("robots/{}/kernels.hpp", m.name);
  std::vector<KernelSignature> sigs;
  std::vector<EmittedFunction::Piece> pieces;
  std::size_t total_ops = 0;
  for (const KernelDef& k : straight_line_kernels(m)) {
    StraightLineFunction fn{static_cast<const KernelSignature&>(k), {}};
    EmittedFunction e = record_and_emit(fn, [&](const auto& in, auto& out) {
      std::vector<const sym::Sym*> ip;
      std::vector<sym::Sym*> op;
      for (const auto& v : in) ip.push_back(v.data());
      for (auto& v : out) op.push_back(v.data());
      k.record(ip, op);
    });
    total_ops += e.operations;
    for (auto& piece : e.pieces) pieces.push_back(std::move(piece));
    sigs.push_back(k);
  }
  const std::vector<CompositeDef> composites = composite_kernels(m);
  for (const auto& c : composites) sigs.push_back(c);

  // Balance the shards by operation count, largest pieces first.
  std::vector<std::size_t> order(pieces.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](auto a, auto b) { return pieces[a].operations > pieces[b].operations; });
  std::vector<std::string> shard_text(shards);
  std::vector<std::size_t> shard_ops(shards, 0);
  for (std::size_t i : order) {
    const auto s = static_cast<std::size_t>(std::min_element(shard_ops.begin(), shard_ops.end()) - shard_ops.begin());
    shard_ops[s] += pieces[i].operations + 1;
    shard_text[s] += "\n" + pieces[i].text;
  }

  FileSet files;
  const std::string ns_open = fmt::format("namespace robots::{} {{\n", m.name);
  const std::string ns_close = fmt::format("}}  // namespace robots::{}\n", m.name);
  files["include/" + include] = header(m, prov, sigs);
  for (int s = 0; s < shards; ++s)
    files[fmt::format("src/kernels_{}.cpp", s)] =
        banner(prov) + fmt::format("#include \"{}\"\n\n#include <algorithm>\n#include <cmath>\n\n", include) + ns_open + shard_text[s] +
        "\n" + ns_close;

  std::string comp = banner(prov) + fmt::format("#include \"{}\"\n\n", include) +
                     "#include \"codegen/lie_group.hpp\"\n#include \"codegen/support/composites.hpp\"\n\n" + ns_open +
                     composite_preamble(m);
  for (const auto& c : composites) {
    comp += fmt::format("\n// {}\nvoid {}({}) {{\n{}}}\n", c.doc, c.name, parameters(c, true), c.body);
  }
  comp += fmt::format("\nconst std::array<codegen::support::KernelInfo, {}> kernel_table{{{{\n", sigs.size());
  for (const auto& s : sigs) comp += table_entry(s);
  comp += "}};\n\n" + ns_close;
  files["src/composites.cpp"] = comp;
  if (stats != nullptr) *stats = {sigs.size(), total_ops};
  return files;
}

}  // namespace codegen
