add_library(sphheat STATIC
  src/kernel.cpp
  src/particles.cpp
  src/box.cpp
  src/material.cpp
  src/parallel.cpp
  src/neighbours.cpp
  src/boundary_conditions.cpp
  src/classify.cpp
  src/operators.cpp
  src/semi_discrete.cpp
  src/stepping.cpp
  src/solver.cpp
  src/exact.cpp
  src/error_measures.cpp
)
add_library(sphheat::sphheat ALIAS sphheat)
target_include_directories(sphheat PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(sphheat PUBLIC cxx_std_17)
set_target_properties(sphheat PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_link_libraries(sphheat PUBLIC Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphheat PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_options(sphheat PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-unknown-pragmas>)
target_compile_definitions(sphheat PUBLIC SPHHEAT_VERSION="${PROJECT_VERSION}")

if(SPHHEAT_BUILD_APP)
  add_executable(sphheat_app app/main.cpp)
  set_target_properties(sphheat_app PROPERTIES OUTPUT_NAME sphheat)
  target_link_libraries(sphheat_app PRIVATE sphheat::sphheat)
endif()
