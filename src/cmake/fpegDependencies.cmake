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
  if(NOT TARGET fpeg::hdf5_hl)
    add_library(fpeg::hdf5_hl UNKNOWN IMPORTED)
    set_target_properties(fpeg::hdf5_hl PROPERTIES
      IMPORTED_LOCATION "${FPEG_HDF5_HL}"
      INTERFACE_LINK_LIBRARIES PkgConfig::HDF5S)
  endif()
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
