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

include(GNUInstallDirs)
# --- MPI build (issue 12) -------------------------------------------------
# FPEG_MPI: AUTO (the default) builds the MPI sweep driver (src/mpi/) when MPI
# and the MPI flavour of HDF5 (Debian: libopenmpi-dev libhdf5-openmpi-dev,
# hdf5-openmpi.pc) and zlib (zlib1g-dev: the ranks deflate the output's
# chunks) are there; ON requires them; OFF never looks.  The MPI build
# links that flavour instead of the serial one (its hdf5.h includes mpi.h);
# rank 0 alone makes HDF5 calls.
set(FPEG_MPI AUTO CACHE STRING "MPI sweep driver: AUTO, ON or OFF")
set_property(CACHE FPEG_MPI PROPERTY STRINGS AUTO ON OFF)
if(NOT FPEG_MPI STREQUAL "OFF")
  set(FPEG_DEPS_MPI ON) # fpegDependencies.cmake looks for them
endif()
# ---------------------------------------------------------------------------
# OpenMP, HDF5 (serial + HL), NLopt, libyaml, GSL: the same file serves the
# installed fpegConfig.cmake.
set(FPEG_DEPS_REQUIRED REQUIRED)
include(${CMAKE_SOURCE_DIR}/src/cmake/fpegDependencies.cmake)
set(HDF5_INCLUDE_DIRS ${HDF5S_INCLUDE_DIRS})
set(HDF5_C_LIBRARIES PkgConfig::HDF5S)
set(HDF5_HL_LIBRARIES fpeg::hdf5_hl)
set(HDF5_DEFINITIONS "")
set(FPEG_MPI_ENABLED OFF) # MPI build (issue 12)
set(FPEG_PC_HDF5 hdf5-serial)
if(FPEG_DEPS_MPI AND NOT fpeg_deps_MPI_MISSING)
  set(FPEG_MPI_ENABLED ON)
  set(HDF5_INCLUDE_DIRS ${HDF5P_INCLUDE_DIRS})
  set(HDF5_C_LIBRARIES PkgConfig::HDF5P MPI::MPI_C PkgConfig::ZLIB)
  set(HDF5_HL_LIBRARIES fpeg::hdf5p_hl)
  set(FPEG_PC_HDF5 "hdf5-openmpi ompi-c zlib")
elseif(FPEG_MPI STREQUAL "ON")
  message(FATAL_ERROR "FPEG_MPI=ON needs ${fpeg_deps_MPI_MISSING}")
endif()
message(STATUS "fpeg: MPI build ${FPEG_MPI_ENABLED} (FPEG_MPI=${FPEG_MPI})")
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

# The library: every .c under src/ (src/engine/, src/models/, ...) but the
# command line (src/cli/), compiled once, position-independent, into the
# static libfpeg.a (tests, benchmarks and the fpeg program link it) and the
# shared libfpeg.so.
file(GLOB_RECURSE FPEG_LIB_SOURCES CONFIGURE_DEPENDS
     RELATIVE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src/*.c)
# src/mpi/: the MPI build's rank driver, added below only in that build.
list(FILTER FPEG_LIB_SOURCES EXCLUDE REGEX "^src/(cli|mpi)/")
set(FPEG_LIB_DEPS OpenMP::OpenMP_C ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES}
    PkgConfig::NLOPT PkgConfig::YAML PkgConfig::GSL m mvec)
set(FPEG_PUBLIC_INCLUDE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(fpeg_obj OBJECT ${FPEG_LIB_SOURCES})
set_target_properties(fpeg_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(fpeg_obj PUBLIC ${FPEG_PUBLIC_INCLUDE}
                           PRIVATE ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_definitions(fpeg_obj PRIVATE
  FPEG_VERSION_STRING="${PROJECT_VERSION}"
  FPEG_GIT_DESCRIBE_STRING="${FPEG_GIT_DESCRIBE}"
  ${HDF5_DEFINITIONS})
# -fno-semantic-interposition: calls inside libfpeg.so stay direct (and
# inlinable), as in the static library.
target_compile_options(fpeg_obj PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT}
                       -fno-semantic-interposition)
target_link_libraries(fpeg_obj PRIVATE ${FPEG_LIB_DEPS})
# Fault injection (tests only): src/fault.h first in every fpeg source.
set(FPEG_FAULT_FLAGS -DFPEG_FAULT_INJECTION -include ${CMAKE_SOURCE_DIR}/src/fault.h)
if(FPEG_FAULT_INJECTION)
  target_compile_options(fpeg_obj PRIVATE ${FPEG_FAULT_FLAGS})
endif()

add_library(fpeg_lib STATIC $<TARGET_OBJECTS:fpeg_obj>)
target_include_directories(fpeg_lib PUBLIC ${FPEG_PUBLIC_INCLUDE})
target_link_libraries(fpeg_lib PUBLIC ${FPEG_LIB_DEPS})

# Soname: libfpeg.so.MAJOR from 1.0 on; before 1.0 every minor version may
# change the ABI, so libfpeg.so.0.MINOR.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(FPEG_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(FPEG_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
add_library(fpeg_shared SHARED $<TARGET_OBJECTS:fpeg_obj>)
target_include_directories(fpeg_shared PUBLIC ${FPEG_PUBLIC_INCLUDE})
target_link_libraries(fpeg_shared PRIVATE ${FPEG_LIB_DEPS})
target_link_options(fpeg_shared PRIVATE -Wl,--no-undefined)
set_target_properties(fpeg_lib PROPERTIES OUTPUT_NAME fpeg EXPORT_NAME fpeg_static)
set_target_properties(fpeg_shared PROPERTIES OUTPUT_NAME fpeg EXPORT_NAME fpeg
  VERSION ${PROJECT_VERSION} SOVERSION ${FPEG_SOVERSION})

# The program links the static library: an installed fpeg needs no
# libfpeg.so at run time (and no RPATH), and runs the same code as the tests.
file(GLOB FPEG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.c)
add_executable(fpeg ${FPEG_CLI_SOURCES})
target_include_directories(fpeg PRIVATE ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_options(fpeg PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT})
if(FPEG_FAULT_INJECTION)
  target_compile_options(fpeg PRIVATE ${FPEG_FAULT_FLAGS})
endif()
target_link_libraries(fpeg PRIVATE fpeg_lib)

if(FPEG_MPI_ENABLED) # MPI build (issue 12): the rank driver
  set(FPEG_MPI_SOURCES ${CMAKE_SOURCE_DIR}/src/mpi/sweep_mpi.c
                       ${CMAKE_SOURCE_DIR}/src/mpi/chunks_mpi.c
                       ${CMAKE_SOURCE_DIR}/src/mpi/opt_mpi.c)
  target_sources(fpeg_obj PRIVATE ${FPEG_MPI_SOURCES})
  target_compile_definitions(fpeg_obj PRIVATE FPEG_HAVE_MPI=1)
  target_compile_definitions(fpeg PRIVATE FPEG_HAVE_MPI=1)
endif()

# Installation: cmake --install build --prefix P
#   bin/fpeg, bin/fpeg-plot (-> share/fpeg/postproc/fpeg-plot, beside its
#   package fpegplot/), lib/libfpeg.so.* and libfpeg.a, include/fpeg/*.h,
#   lib/pkgconfig/fpeg.pc, lib/cmake/fpeg/ (find_package(fpeg)),
#   share/man/man1/fpeg*.1 and man5/fpeg-spec.5 (docs/man/),
#   share/bash-completion/completions/fpeg (src/cli/fpeg.bash-completion).
set(FPEG_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/fpeg)
install(TARGETS fpeg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS fpeg_shared fpeg_lib EXPORT fpegTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/fpeg
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(EXPORT fpegTargets NAMESPACE fpeg:: DESTINATION ${FPEG_CMAKEDIR})
include(CMakePackageConfigHelpers)
configure_file(${CMAKE_SOURCE_DIR}/src/cmake/fpegConfig.cmake.in
               ${CMAKE_BINARY_DIR}/fpegConfig.cmake @ONLY)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/fpegConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/fpegConfig.cmake
              ${CMAKE_BINARY_DIR}/fpegConfigVersion.cmake
              ${CMAKE_SOURCE_DIR}/src/cmake/fpegDependencies.cmake
        DESTINATION ${FPEG_CMAKEDIR})

file(RELATIVE_PATH FPEG_PC_PREFIX_REL "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" FPEG_PC_PREFIX_REL "${FPEG_PC_PREFIX_REL}")
if(FPEG_MPI_ENABLED)
  list(GET HDF5P_LIBRARY_DIRS 0 FPEG_HDF5_LIBDIR)
else()
  list(GET HDF5S_LIBRARY_DIRS 0 FPEG_HDF5_LIBDIR)
endif()
configure_file(${CMAKE_SOURCE_DIR}/src/cmake/fpeg.pc.in
               ${CMAKE_BINARY_DIR}/fpeg.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/fpeg.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

file(GLOB FPEG_MAN1 CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/man/*.1)
file(GLOB FPEG_MAN5 CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/man/*.5)
install(FILES ${FPEG_MAN1} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${FPEG_MAN5} DESTINATION ${CMAKE_INSTALL_MANDIR}/man5)

install(FILES ${CMAKE_SOURCE_DIR}/src/cli/fpeg.bash-completion
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME fpeg)

set(FPEG_PLOTDIR ${CMAKE_INSTALL_DATADIR}/fpeg/postproc)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/postproc/fpeg-plot DESTINATION ${FPEG_PLOTDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/postproc/fpegplot DESTINATION ${FPEG_PLOTDIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
# the Python package over libfpeg.so (finds PREFIX/lib/libfpeg.so)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/postproc/fpeg DESTINATION ${FPEG_PLOTDIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
file(RELATIVE_PATH FPEG_PLOT_LINK "/${CMAKE_INSTALL_BINDIR}"
     "/${FPEG_PLOTDIR}/fpeg-plot")
install(CODE "
  set(_link \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/fpeg-plot\")
  message(STATUS \"Installing: \${_link} -> ${FPEG_PLOT_LINK}\")
  file(REMOVE \"\${_link}\")
  file(CREATE_LINK \"${FPEG_PLOT_LINK}\" \"\${_link}\" SYMBOLIC)
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES
       \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/fpeg-plot\")")

enable_testing()
add_subdirectory(tests)
if(FPEG_MPI_ENABLED) # MPI build (issue 12): tests labelled mpi
  add_subdirectory(tests/mpi)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
