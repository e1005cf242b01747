# sim/: the ODE simulator of TALOS (world, joint drivers, camera), the CVODE reference and
# talos_sim, the closed-loop scenario runner. See docs/sim.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_get_variable(ODE_PRECISION ode precision)
if(NOT ODE_PRECISION STREQUAL "dDOUBLE")
  message(FATAL_ERROR "sim needs the double-precision ODE (ode.pc says precision=${ODE_PRECISION})")
endif()
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
find_package(tinyxml2 REQUIRED)

# Absolute paths, each defined only for the sources that read it: no header needs them as
# macros, and the other sources' compile lines do not name the checkout's folder.
set(SIM_MODEL_PATH_DEFINITIONS
  SIM_TALOS_URDF="${TALOS_URDF}"
  SIM_TALOS_SRDF="${TALOS_SHARED_DIR}/models/talos/talos.srdf"
  SIM_TALOS_BOXES="${TALOS_SHARED_DIR}/models/talos/collision_boxes.yaml")
set(SIM_TASK_DIR_DEFINITION SIM_TALOS_TASK_DIR="${PROJECT_SOURCE_DIR}/models/talos/tasks")

# Robot-independent parts: URDF -> bodies, SRDF, collision boxes, ODE world, drivers, camera.
add_library(sim_core STATIC
  src/robot_description.cpp
  src/srdf.cpp
  src/collision_boxes.cpp
  src/stl_mesh.cpp
  src/world.cpp
  src/joint_drivers.cpp
  src/camera.cpp
  src/scenario.cpp)
target_include_directories(sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_core PUBLIC Eigen3::Eigen PkgConfig::ODE urdfdom::urdfdom_model tinyxml2::tinyxml2
  yaml-cpp fmt::fmt fb_host runtime_core mpc_task)

# TALOS binding: generated kernels, CVODE reference, controllers, the scenario loop.
add_library(sim_talos STATIC
  src/talos_model.cpp
  src/cvode_reference.cpp
  src/policy_follower.cpp
  src/hold_controller.cpp
  src/run_outcome.cpp
  src/run_recorder.cpp
  src/controller_thread.cpp
  src/closed_loop.cpp
  src/metrics.cpp)
target_link_libraries(sim_talos PUBLIC sim_core fb_urdf robot_talos
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
set_property(SOURCE src/talos_model.cpp APPEND PROPERTY COMPILE_DEFINITIONS ${SIM_MODEL_PATH_DEFINITIONS})

# The look-first stance planner: a look with the head down, then the task planned for what it saw;
# the stance it chose written to stance.json and read back.
add_library(sim_stance STATIC src/look_first.cpp src/stance_file.cpp)
target_link_libraries(sim_stance PUBLIC sim_talos mpc PRIVATE yaml-cpp)

add_executable(talos_sim apps/talos_sim.cpp)
target_link_libraries(talos_sim PRIVATE sim_stance CLI11::CLI11)
target_compile_definitions(talos_sim PRIVATE ${SIM_TASK_DIR_DEFINITION}
  SIM_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_run.py"
  PLOT_PYTHON="${PLOT_PYTHON}"
  SIM_BUS_CONFIG="${PROJECT_SOURCE_DIR}/firmware_bridge/config/talos_can.yaml")

add_subdirectory(tests)
