# FindMumpsSeq: Debian's sequential double-precision MUMPS (libmumps-seq-dev), the library
# Ipopt 3.11 itself links. Defines the imported target MumpsSeq::dmumps.
include(FindPackageHandleStandardArgs)
find_path(MumpsSeq_INCLUDE_DIR dmumps_c.h)
find_library(MumpsSeq_LIBRARY NAMES dmumps_seq)
find_package_handle_standard_args(MumpsSeq REQUIRED_VARS MumpsSeq_LIBRARY MumpsSeq_INCLUDE_DIR)
if(MumpsSeq_FOUND AND NOT TARGET MumpsSeq::dmumps)
  add_library(MumpsSeq::dmumps UNKNOWN IMPORTED)
  set_target_properties(MumpsSeq::dmumps PROPERTIES
    IMPORTED_LOCATION "${MumpsSeq_LIBRARY}"
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${MumpsSeq_INCLUDE_DIR}")
endif()
