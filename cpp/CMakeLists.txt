add_library(afford_core STATIC
  src/error.cpp
  src/shapes.cpp
  src/dynamics.cpp
  src/footprint.cpp
  src/world.cpp
  src/robot.cpp
  src/robot_behaviours.cpp
  src/robot_description.cpp
  src/behaviours.cpp
  src/world_xml.cpp
  src/raycast.cpp
  src/scanner.cpp
  src/features.cpp
  src/relieff.cpp
)
target_include_directories(afford_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afford_core PUBLIC PkgConfig::ODE Eigen3::Eigen tinyxml2::tinyxml2)
target_compile_options(afford_core PRIVATE -Wall -Wextra -Wpedantic)
# The per-pixel feature kernels vectorise only when sqrt and divisions may be evaluated without
# errno or traps; neither changes a result. No contraction into fused multiply-adds, so the
# baseline and AVX2 copies of each kernel give the same bits.
set_source_files_properties(src/features.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
# ReliefF's neighbour sums multiply and then add: no contraction into fused multiply-adds (which
# GCC would make of the AVX-512 intrinsics), so every SIMD level gives the same bits.
set_source_files_properties(src/relieff.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
