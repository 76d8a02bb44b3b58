find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per folder of tests/; a new *_test.cpp is picked up by itself.
function(drape_test_suite name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main drape_warnings)
  target_compile_definitions(${name} PRIVATE
    DRAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DRAPE_BINARY="$<TARGET_FILE:drape>")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300)
endfunction()

drape_test_suite(test_lang lang drape_lang)
drape_test_suite(test_compiler compiler drape_compiler)
drape_test_suite(test_body runtime/body drape_runtime_body)
drape_test_suite(test_solver runtime/solver drape_runtime_solver)
drape_test_suite(test_pattern runtime/pattern drape_runtime_pattern)
drape_test_suite(test_io runtime/io drape_runtime_io drape_runtime_pattern)
drape_test_suite(test_player runtime/player drape_runtime)
drape_test_suite(test_cli cli drape_runtime)
if(TARGET test_cli)
  add_dependencies(test_cli drape)
endif()
drape_test_suite(test_sketch sketch drape_sketch)
if(TARGET test_sketch)
  add_dependencies(test_sketch drape)
endif()
