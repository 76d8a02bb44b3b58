cmake_minimum_required(VERSION 3.25)
project(drape VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the solver is the hot path and tests simulate real scenes.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DRAPE_WERROR "Treat warnings as errors (on in CI)" OFF)
option(DRAPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DRAPE_BUILD_TESTS "Build the test suites" ON)
option(DRAPE_BUILD_BENCH "Build the benchmarks" ON)

find_package(pegtl 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_library(DRAPE_STB_LIB stb REQUIRED)  # Debian's compiled stb (stb_image_write for PNG)

# Our own warning flags; third-party headers come in as SYSTEM so they don't count.
add_library(drape_warnings INTERFACE)
target_compile_options(drape_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough)
if(DRAPE_WERROR)
  target_compile_options(drape_warnings INTERFACE -Werror)
endif()

if(DRAPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Third-party include paths as SYSTEM.
add_library(drape_thirdparty INTERFACE)
target_include_directories(drape_thirdparty SYSTEM INTERFACE /usr/include/stb)
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(drape_thirdparty SYSTEM INTERFACE ${_eigen_inc})
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
if(_om_inc)
  target_include_directories(drape_thirdparty SYSTEM INTERFACE ${_om_inc})
endif()
target_compile_definitions(drape_thirdparty INTERFACE _USE_MATH_DEFINES)

# Helper: a library from every .cpp below a folder (new files are picked up on the next build).
function(drape_library name dir)
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT _srcs)
    # A part with no sources yet still gets a real (empty) library, so links stay uniform.
    set(_srcs ${CMAKE_CURRENT_BINARY_DIR}/${name}_empty.cpp)
    file(WRITE ${_srcs} "// ${dir} has no sources yet\n")
  endif()
  add_library(${name} STATIC ${_srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE drape_warnings)
endfunction()

# One library per stage; the links are the one-way rule lang -> compiler -> runtime.
drape_library(drape_lang lang)
target_link_libraries(drape_lang PUBLIC taocpp::pegtl fmt::fmt drape_thirdparty)

drape_library(drape_compiler compiler)
target_link_libraries(drape_compiler PUBLIC drape_lang drape_thirdparty nlohmann_json::nlohmann_json)

# The runtime has parts; each is its own library so a part builds and tests alone.
drape_library(drape_runtime_body runtime/body)
target_link_libraries(drape_runtime_body PUBLIC drape_compiler drape_thirdparty OpenMeshCore TinyGLTF::TinyGLTF Threads::Threads)
drape_library(drape_runtime_solver runtime/solver)
target_link_libraries(drape_runtime_solver PUBLIC drape_thirdparty Threads::Threads)
drape_library(drape_runtime_pattern runtime/pattern)
target_link_libraries(drape_runtime_pattern PUBLIC drape_compiler drape_thirdparty OpenMeshCore)
drape_library(drape_runtime_io runtime/io)
target_link_libraries(drape_runtime_io PUBLIC drape_runtime_body drape_thirdparty TinyGLTF::TinyGLTF ${DRAPE_STB_LIB} nlohmann_json::nlohmann_json)
drape_library(drape_runtime_player runtime/player)
target_link_libraries(drape_runtime_player PUBLIC drape_compiler drape_runtime_body drape_runtime_solver drape_runtime_pattern drape_runtime_io)
add_library(drape_runtime INTERFACE)
target_link_libraries(drape_runtime INTERFACE drape_runtime_player)

# Sketches (strokes on a picture -> a style); on top of the stages, used by cli/ only.
drape_library(drape_sketch sketch)
target_link_libraries(drape_sketch PUBLIC drape_lang drape_runtime_io drape_thirdparty nlohmann_json::nlohmann_json fmt::fmt)

add_subdirectory(cli)
if(DRAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DRAPE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
