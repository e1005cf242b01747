# Support code that generated kernel libraries link: SE(3) Lie group and dense sensitivity
# algebra. Depends on Eigen only, so a robot library carries no parser dependencies.
add_library(codegen_support STATIC src/lie_group.cpp)
target_include_directories(codegen_support PUBLIC include)
target_link_libraries(codegen_support PUBLIC Eigen3::Eigen)

# The generator's core: URDF/options parsing, the kinematic tree, the templated algorithms,
# the symbolic recorder and emitter, and the run-time reference implementation.
add_library(codegen_core STATIC
  src/options_loader.cpp
  src/model_loader.cpp
  src/symbolic.cpp
  src/emitter.cpp
  src/kernel_set.cpp
  src/composite_set.cpp
  src/row_kernel.cpp
  src/library_writer.cpp
  src/reference.cpp)
target_include_directories(codegen_core PUBLIC include)
target_link_libraries(codegen_core PUBLIC codegen_support urdfdom::urdfdom_model yaml-cpp fmt::fmt)

add_executable(robot_codegen src/main.cpp)
target_link_libraries(robot_codegen PRIVATE codegen_core CLI11::CLI11)
