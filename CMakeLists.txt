cmake_minimum_required(VERSION 3.18)
project(motion_align VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOTION_ALIGN_PYTHON "Build the pybind11 module motion_align._native" ON)
option(MOTION_ALIGN_TESTS "Build the GoogleTest unit tests" ON)
set(MOTION_ALIGN_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

set(MOTION_ALIGN_WARNINGS -Wall -Wextra -Wpedantic)
if(MOTION_ALIGN_SANITIZE)
  add_compile_options(-fsanitize=${MOTION_ALIGN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${MOTION_ALIGN_SANITIZE})
endif()

add_subdirectory(native)

if(MOTION_ALIGN_PYTHON)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(native/bindings)
endif()

if(MOTION_ALIGN_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests/cpp)
endif()
