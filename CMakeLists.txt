cmake_minimum_required(VERSION 3.18)
project(afford VERSION 0.2.0 LANGUAGES CXX)

# What to build. The wheel build (scikit-build-core) turns the Python module on and
# the C++ tests off; the test command builds the core and tests under sanitizers.
option(AFFORD_BUILD_PYTHON "Build the _core Python extension" OFF)
option(AFFORD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AFFORD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AFFORD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

if(AFFORD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The fuzz build instruments the core for coverage too, so libFuzzer sees into the loader.
if(AFFORD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# System libraries, each found with a message naming the Debian package to install.
find_package(PkgConfig)
if(NOT PKG_CONFIG_FOUND)
  message(FATAL_ERROR "afford: pkg-config not found. Install it with: apt-get install pkg-config")
endif()
pkg_check_modules(ODE IMPORTED_TARGET ode)
if(NOT ODE_FOUND)
  message(FATAL_ERROR "afford: the Open Dynamics Engine (ode.pc) was not found. Install it with: apt-get install libode-dev")
endif()
find_package(Eigen3 3.3 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "afford: Eigen 3 was not found. Install it with: apt-get install libeigen3-dev")
endif()
find_package(tinyxml2 QUIET CONFIG)
if(NOT TARGET tinyxml2::tinyxml2)
  pkg_check_modules(TINYXML2 IMPORTED_TARGET tinyxml2)
  if(NOT TINYXML2_FOUND)
    message(FATAL_ERROR "afford: tinyxml2 was not found. Install it with: apt-get install libtinyxml2-dev")
  endif()
  add_library(tinyxml2::tinyxml2 ALIAS PkgConfig::TINYXML2)
endif()

add_subdirectory(cpp)

if(AFFORD_BUILD_PYTHON)
  add_subdirectory(bindings)
  install(DIRECTORY worlds/ DESTINATION afford/worlds)
endif()

if(AFFORD_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    message(FATAL_ERROR "afford: GoogleTest was not found. Install it with: apt-get install libgtest-dev")
  endif()
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(AFFORD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
