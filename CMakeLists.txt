cmake_minimum_required(VERSION 3.25)
project(fpeg VERSION 0.1.0 LANGUAGES C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

option(FPEG_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(FPEG_WERROR "Treat warnings as errors" OFF)
option(FPEG_FAULT_INJECTION
       "Fault-injection hooks (src/fault.h) in fpeg itself; the tests build their own tests/fpeg_fault" OFF)

find_package(OpenMP REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
# HDF5: Debian ships a serial and an MPI flavour side by side, and installing
# libhdf5-openmpi-dev points the generic hdf5.pc (and h5cc) at the MPI one.
# The serial build names its flavour explicitly: hdf5-serial.pc, and the
# high-level library from the same directory.
pkg_check_modules(HDF5S REQUIRED IMPORTED_TARGET hdf5-serial)
find_library(FPEG_HDF5_HL NAMES hdf5_hl HINTS ${HDF5S_LIBRARY_DIRS}
             NO_DEFAULT_PATH REQUIRED)
set(HDF5_INCLUDE_DIRS ${HDF5S_INCLUDE_DIRS})
set(HDF5_C_LIBRARIES PkgConfig::HDF5S)
set(HDF5_HL_LIBRARIES ${FPEG_HDF5_HL})
set(HDF5_DEFINITIONS "")
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)

# Git description for provenance (fpeg_git_describe()).
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE FPEG_GIT_DESCRIBE
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FPEG_GIT_DESCRIBE)
  set(FPEG_GIT_DESCRIBE "unknown")
endif()

set(FPEG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
    -Wmissing-prototypes -Wpointer-arith -Wcast-qual -Wwrite-strings
    -Wformat=2 -Wundef -Wvla)
if(FPEG_WERROR)
  list(APPEND FPEG_WARNINGS -Werror)
endif()

# IEEE semantics are kept (no -ffast-math: NaN checks must work).
# -fno-math-errno lets the vectoriser call glibc's libmvec variants;
# -fno-trapping-math lets it if-convert the selects of the realgas cv(T)
# polynomial on AVX2/SSE (we never trap on floating-point exceptions; NaN
# and infinity are still honoured).
set(FPEG_OPT -fno-math-errno -fno-trapping-math)
if(FPEG_SANITIZE)
  list(APPEND FPEG_OPT -fsanitize=address,undefined -fno-omit-frame-pointer
       -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

file(GLOB FPEG_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
add_library(fpeg_lib STATIC ${FPEG_LIB_SOURCES})
set_target_properties(fpeg_lib PROPERTIES OUTPUT_NAME fpeg)
target_include_directories(fpeg_lib PUBLIC ${CMAKE_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_definitions(fpeg_lib PRIVATE
  FPEG_VERSION_STRING="${PROJECT_VERSION}"
  FPEG_GIT_DESCRIBE_STRING="${FPEG_GIT_DESCRIBE}"
  ${HDF5_DEFINITIONS})
target_compile_options(fpeg_lib PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT})
# Fault injection (tests only): src/fault.h first in every fpeg source.
set(FPEG_FAULT_FLAGS -DFPEG_FAULT_INJECTION -include ${CMAKE_SOURCE_DIR}/src/fault.h)
if(FPEG_FAULT_INJECTION)
  target_compile_options(fpeg_lib PRIVATE ${FPEG_FAULT_FLAGS})
endif()
target_link_libraries(fpeg_lib PUBLIC OpenMP::OpenMP_C ${HDF5_HL_LIBRARIES}
  ${HDF5_C_LIBRARIES} PkgConfig::NLOPT PkgConfig::YAML PkgConfig::GSL m)

file(GLOB FPEG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.c)
add_executable(fpeg ${FPEG_CLI_SOURCES})
target_include_directories(fpeg PRIVATE ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_options(fpeg PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT})
if(FPEG_FAULT_INJECTION)
  target_compile_options(fpeg PRIVATE ${FPEG_FAULT_FLAGS})
endif()
target_link_libraries(fpeg PRIVATE fpeg_lib)

enable_testing()
add_subdirectory(tests)
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
