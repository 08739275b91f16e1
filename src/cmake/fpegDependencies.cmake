# What libfpeg links against, found the same way by the build (CMakeLists.txt)
# and by the installed package config (fpegConfig.cmake), so the two cannot
# disagree.  Set FPEG_DEPS_REQUIRED to REQUIRED for a fatal error on the
# first missing one; otherwise fpeg_deps_MISSING lists what was not found.
#
# Targets: OpenMP::OpenMP_C, PkgConfig::HDF5S (serial HDF5),
# fpeg::hdf5_hl (its high-level library), PkgConfig::NLOPT, PkgConfig::YAML,
# PkgConfig::GSL; the C math library m and glibc's vector math library mvec
# (the libmvec variants of sin/exp/log the vectoriser calls) link by name.
set(fpeg_deps_MISSING "")

# An imported target for the high-level library lib of one HDF5 flavour.
function(fpeg_deps_hdf5_hl target lib hdf5)
  if(NOT TARGET ${target})
    add_library(${target} UNKNOWN IMPORTED)
    set_target_properties(${target} PROPERTIES IMPORTED_LOCATION "${lib}"
                          INTERFACE_LINK_LIBRARIES ${hdf5})
  endif()
endfunction()

find_package(OpenMP ${FPEG_DEPS_REQUIRED} QUIET COMPONENTS C)
if(NOT OpenMP_C_FOUND)
  list(APPEND fpeg_deps_MISSING OpenMP)
endif()

find_package(PkgConfig ${FPEG_DEPS_REQUIRED} QUIET)
if(NOT PKG_CONFIG_FOUND)
  list(APPEND fpeg_deps_MISSING pkg-config)
  return()
endif()

# HDF5: Debian ships a serial and an MPI flavour side by side, and installing
# libhdf5-openmpi-dev points the generic hdf5.pc (and h5cc) at the MPI one.
# fpeg names its flavour explicitly: hdf5-serial.pc, and the high-level
# library from the same directory.
pkg_check_modules(HDF5S ${FPEG_DEPS_REQUIRED} QUIET IMPORTED_TARGET hdf5-serial)
if(HDF5S_FOUND)
  find_library(FPEG_HDF5_HL NAMES hdf5_hl HINTS ${HDF5S_LIBRARY_DIRS}
               NO_DEFAULT_PATH ${FPEG_DEPS_REQUIRED})
endif()
if(HDF5S_FOUND AND FPEG_HDF5_HL)
  fpeg_deps_hdf5_hl(fpeg::hdf5_hl "${FPEG_HDF5_HL}" PkgConfig::HDF5S)
else()
  list(APPEND fpeg_deps_MISSING "HDF5 serial (hdf5-serial.pc, libhdf5_hl)")
endif()

foreach(_fpeg_dep NLOPT:nlopt YAML:yaml-0.1 GSL:gsl)
  string(REPLACE ":" ";" _fpeg_dep "${_fpeg_dep}")
  list(GET _fpeg_dep 0 _fpeg_prefix)
  list(GET _fpeg_dep 1 _fpeg_module)
  pkg_check_modules(${_fpeg_prefix} ${FPEG_DEPS_REQUIRED} QUIET
                    IMPORTED_TARGET ${_fpeg_module})
  if(NOT ${_fpeg_prefix}_FOUND)
    list(APPEND fpeg_deps_MISSING ${_fpeg_module})
  endif()
endforeach()
unset(_fpeg_dep)
unset(_fpeg_prefix)
unset(_fpeg_module)

# The MPI build (issue 12; FPEG_DEPS_MPI set, never required here): MPI::MPI_C
# and HDF5's MPI flavour, PkgConfig::HDF5P (hdf5-openmpi.pc) with its
# high-level library fpeg::hdf5p_hl, and zlib, PkgConfig::ZLIB (the ranks
# deflate the output's chunks as HDF5's filter does; HDF5 needs it anyway).
# fpeg_deps_MPI_MISSING lists what was not found.
if(FPEG_DEPS_MPI)
  set(fpeg_deps_MPI_MISSING "")
  find_package(MPI QUIET COMPONENTS C)
  if(NOT MPI_C_FOUND)
    list(APPEND fpeg_deps_MPI_MISSING "MPI (libopenmpi-dev)")
  endif()
  pkg_check_modules(HDF5P QUIET IMPORTED_TARGET hdf5-openmpi)
  if(HDF5P_FOUND)
    find_library(FPEG_HDF5P_HL NAMES hdf5_hl HINTS ${HDF5P_LIBRARY_DIRS}
                 NO_DEFAULT_PATH)
  endif()
  if(HDF5P_FOUND AND FPEG_HDF5P_HL)
    fpeg_deps_hdf5_hl(fpeg::hdf5p_hl "${FPEG_HDF5P_HL}" PkgConfig::HDF5P)
  else()
    list(APPEND fpeg_deps_MPI_MISSING
         "HDF5 MPI flavour (libhdf5-openmpi-dev: hdf5-openmpi.pc, libhdf5_hl)")
  endif()
  pkg_check_modules(ZLIB QUIET IMPORTED_TARGET zlib)
  if(NOT ZLIB_FOUND)
    list(APPEND fpeg_deps_MPI_MISSING "zlib (zlib1g-dev: zlib.pc)")
  endif()
endif()
