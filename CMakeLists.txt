cmake_minimum_required(VERSION 3.22)
project(mbc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MBC_WERROR "Treat warnings as errors on mbc targets" ON)
# docs/reliability.md: MBC_FUZZ builds the libFuzzer targets of tests/fuzz
# (clang only, with AddressSanitizer and UndefinedBehaviorSanitizer);
# MBC_SANITIZE=address,undefined or thread instruments every target.
option(MBC_FUZZ "Build tests/fuzz as libFuzzer targets (clang)" OFF)
option(MBC_BENCHMARKS "Build tests/benchmarks (not part of ctest)" ON)
set(MBC_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")

if(MBC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MBC_FUZZ=ON needs clang (CC=clang-14 CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(MBC_SANITIZE)
  add_compile_options(-fsanitize=${MBC_SANITIZE} -fno-omit-frame-pointer)
  if(MBC_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
    # GCC 12's vptr, null and alignment checks break the pointer-to-member
    # call through which LCM's C++ wrapper (lcm-cpp-impl.hpp) calls every
    # subscriber: they report the live subscription as null or misaligned,
    # and with the reports suppressed the handler ran on a wrong `this`
    # (messages lost in lcm_bus_test). Those three checks stay off here; the
    # fuzzing build (clang) keeps them.
    add_compile_options($<$<CXX_COMPILER_ID:GNU>:-fno-sanitize=vptr,null,alignment>)
  endif()
  # GCC 12 with the sanitizers warns "may be used uninitialized" inside
  # std::regex and std::function; the Release build keeps the warnings' gate.
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=${MBC_SANITIZE})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(MbcHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Java 11 REQUIRED COMPONENTS Development)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(Simbody REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(TINYXML_LIBRARY tinyxml REQUIRED)

# Where the model and the configuration live; code reaches them only through
# these definitions (never through paths relative to the working directory).
add_library(mbc_paths INTERFACE)
target_compile_definitions(mbc_paths INTERFACE
  MBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MBC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  MBC_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  MBC_BINARY_DIR="${PROJECT_BINARY_DIR}")

# The virtual environment of PyPI packages that scripts/install-deps.sh makes.
if(DEFINED ENV{MBC_VENV})
  set(mbc_venv_default $ENV{MBC_VENV})
else()
  set(mbc_venv_default /var/cache/mbc/venv)
endif()
set(MBC_VENV ${mbc_venv_default} CACHE PATH "Virtual environment of mbc's PyPI packages")

enable_testing()
include(GoogleTest)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_subdirectory(lcmtypes)
add_subdirectory(yaml)
add_subdirectory(bus)
add_subdirectory(models)
add_subdirectory(controller)
add_subdirectory(simulator)
add_subdirectory(tools)
add_subdirectory(tests)
