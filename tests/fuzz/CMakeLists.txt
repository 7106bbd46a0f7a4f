# libFuzzer targets; configure with CXX=clang++ -DAFFORD_FUZZ=ON (the test command does).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "afford: AFFORD_FUZZ needs clang (configure with CXX=clang++; apt-get install clang)")
endif()
add_executable(world_xml_fuzzer world_xml_fuzzer.cpp)
target_link_libraries(world_xml_fuzzer PRIVATE afford_core)
target_compile_options(world_xml_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(world_xml_fuzzer PRIVATE -fsanitize=fuzzer)
target_compile_definitions(world_xml_fuzzer PRIVATE AFFORD_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
