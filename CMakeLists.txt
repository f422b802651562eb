cmake_minimum_required(VERSION 3.20)
project(loom VERSION 0.1 LANGUAGES CXX)

# Loom: adaptive anisotropic cloth simulation with exact geometry.
# Modules (one library target each, dependencies point one way):
#   core <- remesh <-\
#   core <- physics <--- experiments <- loom (CLI)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(LOOM_KEEP_ASSERTS "Keep assert() and CGAL preconditions on in optimised builds" ON)
option(LOOM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LOOM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Optimised, but assertions kept (tests rely on CGAL preconditions and assert()).
if(LOOM_KEEP_ASSERTS)
  set(CMAKE_CXX_FLAGS_RELEASE "-O2")
else()
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG -DCGAL_NDEBUG")
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
# oneTBB (Debian libtbb-dev ships TBBConfig.cmake): core's deterministic parallel loops run on it,
# the command line sets its thread count (tbb::global_control).
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GMP REQUIRED IMPORTED_TARGET gmp gmpxx)

# Every module: sources in <module>/src (globbed), headers in <module>/include/loom/<module>/.
function(loom_module name)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/*.cpp)
  add_library(loom_${name} STATIC ${srcs})
  add_library(loom::${name} ALIAS loom_${name})
  target_include_directories(loom_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
endfunction()

loom_module(core)
target_link_libraries(loom_core PUBLIC CGAL::CGAL Eigen3::Eigen nlohmann_json::nlohmann_json)
# TBB stays out of core's headers (core/parallel.hpp wraps it), so only core's sources see it.
target_link_libraries(loom_core PRIVATE TBB::tbb)

loom_module(remesh)
target_link_libraries(loom_remesh PUBLIC loom::core)

# physics sees only flat Eigen arrays: no CGAL include directories reach it except through
# core's CGAL-free headers (checked by the before-stop hook and tests/experiments/layout_test).
loom_module(physics)
target_link_libraries(loom_physics PUBLIC loom::core Eigen3::Eigen PkgConfig::GMP)
# CHOLMOD (SuiteSparse): Debian ships neither a CMake package nor a .pc file for it.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(loom_physics PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(loom_physics PUBLIC ${CHOLMOD_LIBRARY})
# The OpenMP runtime CHOLMOD runs on (libgomp with GCC): cholmod_solver.cpp sets its
# max-active-levels (IntegratorParams::cholmod_openmp); no Loom source uses OpenMP pragmas.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(loom_physics PRIVATE ${OpenMP_CXX_LIBRARIES})

loom_module(experiments)
target_link_libraries(loom_experiments PUBLIC loom::core loom::remesh loom::physics PNG::PNG
                      Threads::Threads)
target_link_libraries(loom_experiments PRIVATE TBB::tbb)  # the command line's thread count

add_executable(loom experiments/main.cpp)
target_link_libraries(loom PRIVATE loom::experiments)

if(LOOM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One fast and one slow test program per module: tests/<module>/*_test.cpp are fast,
  # tests/<module>/*_slow.cpp are slow (CTest labels `fast` and `slow`).
  function(loom_tests module)
    foreach(kind test slow)
      file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${module}/*_${kind}.cpp)
      if(srcs)
        if(kind STREQUAL "test")
          set(label fast)
        else()
          set(label slow)
        endif()
        set(exe ${module}_${label}_tests)
        add_executable(${exe} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/tests/support/test_support.cpp)
        target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
        # Each module's tests link only that module, so one module's tests build while another
        # module is being changed; only the experiments tests (which run the CLI) need `loom`.
        target_link_libraries(${exe} PRIVATE loom::${module} GTest::gtest GTest::gtest_main)
        target_compile_definitions(${exe} PRIVATE
          LOOM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
          LOOM_LOOM_EXE="${CMAKE_BINARY_DIR}/bin/loom")
        if(module STREQUAL "experiments")
          add_dependencies(${exe} loom)
        endif()
        if(module STREQUAL "core" OR module STREQUAL "physics")
          # thread-count independence tests limit the threads with tbb::global_control
          target_link_libraries(${exe} PRIVATE TBB::tbb)
        endif()
        gtest_discover_tests(${exe} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
      endif()
    endforeach()
  endfunction()
  foreach(m core remesh physics experiments)
    loom_tests(${m})
  endforeach()
endif()

if(LOOM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(src ${bench_srcs})
    # bench/<module>_<what>_bench.cpp links loom::<module> only.
    get_filename_component(name ${src} NAME_WE)
    string(REGEX MATCH "^[a-z]+" module ${name})
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE loom::${module} benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE LOOM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()
