# xxhash as the imported target uvc::xxhash (Debian ships a pkg-config file but no CMake package).
# The build and the installed uvcConfig.cmake both include this file, so the exported targets name
# uvc::xxhash and never a path on the machine that built them.
if(NOT TARGET uvc::xxhash)
  find_path(UVC_XXHASH_INCLUDE_DIR xxhash.h)
  find_library(UVC_XXHASH_LIBRARY NAMES xxhash)
  if(UVC_XXHASH_INCLUDE_DIR AND UVC_XXHASH_LIBRARY)
    add_library(uvc::xxhash UNKNOWN IMPORTED)
    set_target_properties(uvc::xxhash PROPERTIES
      IMPORTED_LOCATION "${UVC_XXHASH_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${UVC_XXHASH_INCLUDE_DIR}")
  endif()
endif()
