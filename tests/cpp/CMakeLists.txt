include(GoogleTest)
foreach(name world_test world_xml_test robot_test behaviours_test raycast_test scanner_test features_test
             relieff_test)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE afford_core GTest::gtest_main)
  # The tests may look inside the core: its private headers (robot_ode.hpp, world_ode.hpp, ...).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
  target_compile_definitions(${name} PRIVATE AFFORD_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds"
                                             AFFORD_FUZZ_REGRESSIONS_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz/regressions")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST)
endforeach()
