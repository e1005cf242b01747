// robot_codegen: URDF + options -> a robot's straight-line kernel library.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "codegen/library_writer.hpp"
#include "codegen/model_loader.hpp"

namespace fs = std::filesystem;

namespace {

// Writes every file next to its destination first and renames it into place, so that a
// failure leaves the output directory as it was (a rename is atomic).
void write_files(const fs::path& out, const codegen::FileSet& files) {
  std::vector<std::pair<fs::path, fs::path>> staged;
  try {
    for (const auto& [rel, text] : files) {
      const fs::path target = out / rel;
      fs::create_directories(target.parent_path());
      fs::path tmp = target;
      tmp += ".tmp";
      std::ofstream f(tmp, std::ios::binary);
      f << text;
      f.close();
      if (!f) throw std::runtime_error(fmt::format("{}: cannot write", tmp.string()));
      staged.emplace_back(tmp, target);
    }
  } catch (...) {
    for (const auto& [tmp, target] : staged) fs::remove(tmp);
    throw;
  }
  for (const auto& [tmp, target] : staged) fs::rename(tmp, target);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Generates straight-line C++ kinematics, dynamics and derivative kernels for one robot from its URDF "
               "and an options file (base type, locked joints, operational frames, contacts)."};
  std::string urdf, options, out, stamp;
  int shards = 6;
  bool quiet = false;
  app.add_option("--urdf", urdf, "robot description (URDF)")->required();
  app.add_option("--options", options, "models/<robot>/options.yaml")->required();
  app.add_option("--out", out, "output directory (include/robots/<robot>/kernels.hpp, src/*.cpp)")->required();
  app.add_option("--shards", shards, "number of source files the straight-line kernels are spread over")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--stamp", stamp, "file to touch after a successful run (for build systems)");
  app.add_flag("--quiet", quiet, "print nothing on success");
  app.footer(fmt::format("robot_codegen {}. Exit status: 0 on success, 1 on bad input (the message names the file and "
                         "element), 2 on usage errors.",
                         codegen::kGeneratorVersion));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    const auto start = std::chrono::steady_clock::now();
    const codegen::ModelOptions opts = codegen::load_options(options);
    const codegen::RobotModel model = codegen::load_model(urdf, opts);
    const codegen::Provenance prov{fs::path(urdf).filename().string(), codegen::file_hash(urdf),
                                   fs::path(options).filename().string(), codegen::file_hash(options)};
    codegen::LibraryStats stats;
    const codegen::FileSet files = codegen::generate_library(model, prov, shards, &stats);
    write_files(out, files);
    if (!stamp.empty()) {
      std::ofstream s(stamp);
      s << prov.urdf_hash << ' ' << prov.options_hash << '\n';
      s.close();
      if (!s) throw std::runtime_error(fmt::format("{}: cannot write the stamp", stamp));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!quiet)
      std::cout << fmt::format("robot_codegen: {} (nq {}, nv {}, {} frames, {} contact sets): {} kernels, {} "
                               "operations, {} files in {} ({:.1f} s)\n",
                               model.name, model.nq(), model.nv(), model.frames.size(), model.contact_sets.size(),
                               stats.kernels, stats.operations, files.size(), out, seconds);
    return 0;
  } catch (const codegen::ModelError& e) {
    std::cerr << "robot_codegen: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "robot_codegen: error: " << e.what() << '\n';
    return 1;
  }
}
