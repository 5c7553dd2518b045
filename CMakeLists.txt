cmake_minimum_required(VERSION 3.25)
project(cablessail VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CABLESSAIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CABLESSAIL_BUILD_TESTS "Build the test suite" ON)
option(CABLESSAIL_BUILD_BENCH "Build the benchmarks" ON)
option(CABLESSAIL_FUZZ "Build the libFuzzer target tests/fuzz (needs clang)" OFF)
# Unity build of the three libraries and the server: each compiles its sources in batches of 8,
# so the JSON, Eigen and HTTP headers and their template instances are compiled once per batch
# instead of once per file (the server alone: 484 -> 236 s of compiler time). scripts/serve.sh
# and the Release stage of .ci/run use it (a bare machine serves sooner, and CI tests what serve
# builds); the sanitizer stage and day-to-day builds keep one object per file for fast
# incremental rebuilds.
option(CABLESSAIL_UNITY_BUILD "Compile the libraries in unity batches" OFF)
# Static libraries do not link: their objects need not wait for the libraries they use.
set(CMAKE_OPTIMIZE_DEPENDENCIES ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CABLESSAIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Tests scale their work and deadlines by it (tests/support/sanitizer_scale.hpp).
  add_compile_definitions(CABLESSAIL_SANITIZED)
  # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ (std::function in <regex>) when
  # sanitizers are on; the Release build keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

if(CABLESSAIL_FUZZ)
  # Coverage for libFuzzer plus ASan/UBSan in every library; only the fuzz target links libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian builds cpp-httplib as a compiled library; its flags must match the build (SSL layout).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# engine/search: NLopt's COBYLA (libnlopt-cxx-dev) and Boost.Math's normal CDF and quantiles
# (libboost-dev, header-only) for the design_search kind.
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
find_package(Boost 1.74 REQUIRED)
# Debian's cpp-httplib is built with CPPHTTPLIB_OPENSSL_SUPPORT: in-process TLS (SSLServer).
find_package(OpenSSL REQUIRED)

# The executable lives at build/cablessail (docs and scripts rely on that path).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# engine: physics only (Eigen + std). No JSON, SQL, HTTP or threads.
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS engine/*.cpp)
add_library(cablessail_engine STATIC ${ENGINE_SOURCES})
target_include_directories(cablessail_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cablessail_engine PUBLIC Eigen3::Eigen PkgConfig::NLOPT Boost::headers)
# The network's evaluation pass: one rounding per product and per sum, whatever the instruction
# set, so a prediction's bits do not depend on the batch (engine/nn/infer.hpp).
set_source_files_properties(engine/nn/infer.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# jobs: kind registry, JSON adapters, SQLite store, queue, worker pool.
file(GLOB_RECURSE JOBS_SOURCES CONFIGURE_DEPENDS jobs/*.cpp)
file(GLOB_RECURSE API_SOURCES CONFIGURE_DEPENDS api/*.cpp)
# (guard lets engine-only worktrees build before jobs/ and api/ exist)
if(JOBS_SOURCES AND API_SOURCES)
file(GLOB_RECURSE SCHEMA_FILES CONFIGURE_DEPENDS schemas/*.json)
set(EMBEDDED_SCHEMAS ${CMAKE_BINARY_DIR}/generated/schemas_embedded.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_SCHEMAS}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schemas -DOUTPUT=${EMBEDDED_SCHEMAS}
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  DEPENDS ${SCHEMA_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding schemas/*.json")
add_library(cablessail_jobs STATIC ${JOBS_SOURCES} ${EMBEDDED_SCHEMAS})
# The embedded schemas are single string literals past the 64 KiB the standard guarantees; GCC and
# clang take them, and clang's -Woverlength-strings would otherwise warn on every fuzz build.
set_source_files_properties(${EMBEDDED_SCHEMAS} PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)
target_link_libraries(cablessail_jobs PUBLIC cablessail_engine nlohmann_json::nlohmann_json
                                              SQLite::SQLite3 Threads::Threads OpenSSL::Crypto)
target_compile_definitions(cablessail_jobs PUBLIC CABLESSAIL_VERSION="${PROJECT_VERSION}")

# api: HTTP routes and handlers over jobs/.
add_library(cablessail_api STATIC ${API_SOURCES})
target_link_libraries(cablessail_api PUBLIC cablessail_jobs PkgConfig::HTTPLIB OpenSSL::SSL
                                             OpenSSL::Crypto)
set_target_properties(cablessail_engine cablessail_jobs cablessail_api PROPERTIES
                      UNITY_BUILD ${CABLESSAIL_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 8)
# httplib.h includes <resolv.h>, whose `_res` macro breaks Eigen's headers read after it in the
# same unity batch: Eigen comes first in every batch that may include both (api and the server).
set(EIGEN_BEFORE_HTTPLIB "#include <Eigen/Dense>")
set_target_properties(cablessail_api PROPERTIES UNITY_BUILD_CODE_BEFORE_INCLUDE
                                               "${EIGEN_BEFORE_HTTPLIB}")
# The OpenAPI document is built once at start-up from large JSON initialiser lists: optimising
# them buys nothing at run time and costs a third of their compile time. (Per-file options also
# keep them out of the unity batches, so they compile beside them.)
set_source_files_properties(api/openapi.cpp api/openapi_sweeps.cpp api/openapi_statistics.cpp
                            api/openapi_predict.cpp PROPERTIES COMPILE_OPTIONS -O1)
if(CABLESSAIL_UNITY_BUILD)
  # With the batches, the heavy headers are parsed once per target from a precompiled header
  # (Eigen before httplib, as above).
  target_precompile_headers(cablessail_jobs PRIVATE <Eigen/Dense> <nlohmann/json.hpp> <sqlite3.h>
                            <functional> <map> <memory> <mutex> <optional> <string> <vector>)
  target_precompile_headers(cablessail_api PRIVATE <Eigen/Dense> <nlohmann/json.hpp> <httplib.h>
                            <functional> <map> <memory> <optional> <string> <vector>)
endif()
# Where `serve` finds the dashboard without --web-root when no web/dist sits beside its build dir.
set_source_files_properties(api/static_assets.cpp PROPERTIES COMPILE_DEFINITIONS
                            CABLESSAIL_WEB_ROOT="${CMAKE_SOURCE_DIR}/web/dist")

# server: thin main wiring it together.
add_executable(cablessail server/main.cpp server/config.cpp server/client.cpp server/client_output.cpp
                          server/admin.cpp server/predict_cli.cpp)
target_link_libraries(cablessail PRIVATE cablessail_api)
set_target_properties(cablessail PROPERTIES UNITY_BUILD ${CABLESSAIL_UNITY_BUILD}
                                            UNITY_BUILD_CODE_BEFORE_INCLUDE "${EIGEN_BEFORE_HTTPLIB}")
if(CABLESSAIL_UNITY_BUILD)
  target_precompile_headers(cablessail REUSE_FROM cablessail_api)
endif()
endif()

if(CABLESSAIL_FUZZ AND TARGET cablessail_api)
  add_executable(fuzz_request tests/fuzz/fuzz_request.cpp)
  target_link_libraries(fuzz_request PRIVATE cablessail_api)
  target_link_options(fuzz_request PRIVATE -fsanitize=fuzzer)
endif()

if(CABLESSAIL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  foreach(component engine jobs api)
    file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS tests/${component}/*.cpp)
    if(TEST_SOURCES AND TARGET cablessail_${component})
      add_executable(test_${component} ${TEST_SOURCES})
      target_link_libraries(test_${component} PRIVATE cablessail_${component} GTest::gtest GTest::gmock
                                                        GTest::gtest_main)
      target_include_directories(test_${component} PRIVATE ${CMAKE_SOURCE_DIR})
      gtest_discover_tests(test_${component} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endforeach()
  if(TARGET test_api)
    add_dependencies(test_api cablessail)
    target_compile_definitions(test_api PRIVATE CABLESSAIL_BINARY="$<TARGET_FILE:cablessail>"
                                                CABLESSAIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    # The hostile-network probes through the nginx configuration in deploy/ (Debian's nginx).
    find_program(NGINX nginx PATHS /usr/sbin)
    find_package(Python3 COMPONENTS Interpreter)
    if(NGINX AND Python3_FOUND)
      add_test(NAME proxy_probe
               COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/deploy/proxy_probe.py
                       --binary $<TARGET_FILE:cablessail> --proxy --assert)
      set_tests_properties(proxy_probe PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
    endif()
  endif()
  # The Slurm executor against a real two-node Slurm on this machine (deploy/slurm/up.sh, a
  # fixture; down.sh runs after them even when they fail). They share the cluster, so they run
  # one at a time (RESOURCE_LOCK), beside the other tests.
  file(GLOB SLURM_TEST_SOURCES CONFIGURE_DEPENDS tests/slurm/*.cpp)
  if(SLURM_TEST_SOURCES AND TARGET cablessail)
    add_executable(test_slurm ${SLURM_TEST_SOURCES})
    target_link_libraries(test_slurm PRIVATE cablessail_api GTest::gtest GTest::gtest_main)
    target_include_directories(test_slurm PRIVATE ${CMAKE_SOURCE_DIR})
    add_dependencies(test_slurm cablessail)
    target_compile_definitions(test_slurm PRIVATE CABLESSAIL_BINARY="$<TARGET_FILE:cablessail>"
                                                  CABLESSAIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(test_slurm DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED slurm RESOURCE_LOCK slurm)
    add_test(NAME slurm_up COMMAND bash -c "[ -n \"$CABLESSAIL_NO_SLURM\" ] || bash ${CMAKE_SOURCE_DIR}/deploy/slurm/up.sh")
    add_test(NAME slurm_down COMMAND bash ${CMAKE_SOURCE_DIR}/deploy/slurm/down.sh)
    set_tests_properties(slurm_up PROPERTIES FIXTURES_SETUP slurm TIMEOUT 300)
    set_tests_properties(slurm_down PROPERTIES FIXTURES_CLEANUP slurm TIMEOUT 120)
  endif()
  # Tests that talk HTTP to a live server from Python (Debian's python3, standard library only):
  # the walk-through's curl lines run verbatim, every sh block of README.md and docs/, and the
  # Python client.
  find_package(Python3 COMPONENTS Interpreter)
  if(TARGET cablessail AND Python3_Interpreter_FOUND)
    add_test(NAME readme_curl_lines
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_readme_curl
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/contract)
    add_test(NAME python_client
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_client
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/clients/python/tests)
    add_test(NAME metrics_promtool
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_metrics
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/contract)
    add_test(NAME cli_client
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_cli
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/contract)
    add_test(NAME openapi_routes
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_openapi_routes
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/contract)
    # 300 trickling heads against a cap of 50, and the head deadline (plain and TLS).
    add_test(NAME slow_heads
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_slow_heads
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/contract)
    # docs/design.md's layout rules: file and function lengths, include directions.
    add_test(NAME layout_rules
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/layout/check_layout.py
                     ${CMAKE_SOURCE_DIR})
    add_test(NAME docs_commands
             COMMAND ${Python3_EXECUTABLE} -m unittest -v test_docs_commands
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/contract)
    set_tests_properties(readme_curl_lines python_client metrics_promtool cli_client openapi_routes
                         docs_commands slow_heads
                         PROPERTIES TIMEOUT 300
                         ENVIRONMENT "CABLESSAIL_BINARY=$<TARGET_FILE:cablessail>;PYTHONDONTWRITEBYTECODE=1")
    set_tests_properties(docs_commands PROPERTIES TIMEOUT 900)  # a server per page, nine pages
  endif()
endif()

if(CABLESSAIL_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
    foreach(src ${BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      # bench_<component>_*.cpp links that component's library
      string(REGEX MATCH "^bench_([a-z]+)" _m ${name})
      set(lib cablessail_${CMAKE_MATCH_1})
      # design_search runs the kinds, and bench_mission a sweep of them: the jobs library
      if(name MATCHES "^bench_design_" OR name STREQUAL "bench_mission")
        set(lib cablessail_jobs)
      endif()
      if(NOT TARGET ${lib})
        set(lib cablessail_engine)
      endif()
      target_link_libraries(${name} PRIVATE ${lib} benchmark::benchmark)
    endforeach()
  endif()
endif()
