add_library(sphheat STATIC
  src/discretisation/kernel.cpp
  src/geometry/particles.cpp
  src/geometry/box.cpp
  src/geometry/point_grid.cpp
  src/geometry/lattice_fill.cpp
  src/geometry/shape.cpp
  src/geometry/csg.cpp
  src/geometry/cloud.cpp
  src/geometry/surface_mesh.cpp
  src/geometry/bvh.cpp
  src/geometry/mesh_features.cpp
  src/geometry/surface_sampling.cpp
  src/geometry/surface_fill.cpp
  src/geometry/surface_cloud.cpp
  src/geometry/cloud_report.cpp
  src/geometry/patch_select.cpp
  src/physics/material.cpp
  src/parallel.cpp
  src/bandwidth.cpp
  src/discretisation/neighbours.cpp
  src/discretisation/normal_orientation.cpp
  src/physics/datum.cpp
  src/physics/boundary_conditions.cpp
  src/discretisation/classify.cpp
  src/discretisation/operators.cpp
  src/discretisation/positive_laplacian.cpp
  src/discretisation/positive_rows.cpp
  src/discretisation/row_halo.cpp
  src/partition/curve_order.cpp
  src/partition/particle_order.cpp
  src/discretisation/stencil_gradient.cpp
  src/time/semi_discrete.cpp
  src/time/forcing.cpp
  src/time/boundary_forcing.cpp
  src/time/step_kernel.cpp
  src/time/stepping.cpp
  src/time/stability.cpp
  src/time/integrator.cpp
  src/time/explicit_integrators.cpp
  src/time/linear_solve.cpp
  src/time/theta_method.cpp
  src/time/steady_state.cpp
  src/time/adaptive.cpp
  src/solver.cpp
  src/verification/exact.cpp
  src/verification/error_measures.cpp
  src/io/probes.cpp
  src/io/vtk.cpp
  src/io/restart.cpp
  src/io/atomic.cpp
  src/io/file_queue.cpp
  src/io/fields.cpp
)
add_library(sphheat::sphheat ALIAS sphheat)
target_include_directories(sphheat PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(sphheat PUBLIC cxx_std_17)
set_target_properties(sphheat PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_link_libraries(sphheat PUBLIC Eigen3::Eigen Threads::Threads)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphheat PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_options(sphheat PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-unknown-pragmas>)
# No fused multiply-adds: every "same bits" claim (fused step vs two-pass step, thread counts,
# neighbour distances d0*d0 + d1*d1 + d2*d2 at the exact radius, stencil skips) assumes each a*b + c
# rounds twice. GCC's -std=c++17 (CXX_EXTENSIONS OFF) already implies this and x86-64 without
# -march has no FMA, so nothing changes today; the flag keeps it so under -march=native, Clang
# (whose default is 'on') or gnu++17. PUBLIC: the module, the app and the tests compile the
# header-inline kernels (cubic_spline.hpp, step kernels' callers) with the same rule.
target_compile_options(sphheat PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
target_compile_definitions(sphheat PUBLIC SPHHEAT_VERSION="${PROJECT_VERSION}")

# Case files and output writers: the executable's library (the Python module does not need it).
if(SPHHEAT_BUILD_APP)
  find_package(tomlplusplus 3 REQUIRED)
  add_library(sphheat_run STATIC src/io/case_file.cpp src/io/run.cpp src/io/boundary_table.cpp)
  target_link_libraries(sphheat_run PUBLIC sphheat::sphheat PRIVATE tomlplusplus::tomlplusplus)
  target_compile_options(sphheat_run PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-unknown-pragmas>)
  add_executable(sphheat_app app/main.cpp)
  set_target_properties(sphheat_app PROPERTIES OUTPUT_NAME sphheat)
  target_link_libraries(sphheat_app PRIVATE sphheat_run)
endif()
