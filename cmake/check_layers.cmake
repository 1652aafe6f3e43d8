# The layer rule (README.md, "Architecture"), checked on every #include "..." of the sources:
#   core < model < dynamics < analysis < search < report < apps
# A file of one layer includes only headers of its own layer or of lower ones, and a public header
# (include/absorber/...) includes only public headers: the installed API never needs src/.
#
#   cmake -DROOT=<source dir> -P cmake/check_layers.cmake
#
# Exits with an error listing every violation. tests/layers/ holds sources that break each rule;
# the suite runs this script on them too and expects it to fail (tests/CMakeLists.txt).
set(layers core model dynamics analysis search report)
if(NOT ROOT)
  message(FATAL_ERROR "check_layers: pass -DROOT=<directory>")
endif()

# The rank of a layer (apps and the umbrella header above them all); -1 for no layer.
function(layer_rank name out)
  if(name STREQUAL "apps")
    set(${out} 99 PARENT_SCOPE)
  else()
    list(FIND layers "${name}" r)
    set(${out} ${r} PARENT_SCOPE)
  endif()
endfunction()

# A path as an #include names it ("absorber/<layer>/x.hpp" public, "absorber/x.hpp" the umbrella,
# "<layer>/x.hpp" internal): its layer ("" when it names none) and whether it is public.
function(classify path out_layer out_public)
  set(layer "")
  set(public FALSE)
  if(path MATCHES "^absorber/([a-z_]+)/")
    set(layer "${CMAKE_MATCH_1}")
    set(public TRUE)
  elseif(path MATCHES "^absorber/[^/]+$")
    set(layer "apps")  # the umbrella header: above every layer, public
    set(public TRUE)
  elseif(path MATCHES "^([a-z_]+)/")
    set(layer "${CMAKE_MATCH_1}")
  endif()
  set(${out_layer} "${layer}" PARENT_SCOPE)
  set(${out_public} ${public} PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE files RELATIVE "${ROOT}"
  "${ROOT}/src/*.hpp" "${ROOT}/src/*.cpp" "${ROOT}/include/*.hpp" "${ROOT}/apps/*.hpp" "${ROOT}/apps/*.cpp")
set(violations "")
set(checked 0)
foreach(f IN LISTS files)
  # The file's own layer and whether it is public: include/ and src/ hold what #include names.
  set(own "")
  set(public FALSE)
  if(f MATCHES "^include/(absorber/.+)$")
    classify("${CMAKE_MATCH_1}" own public)
  elseif(f MATCHES "^src/(.+/.+)$")
    classify("${CMAKE_MATCH_1}" own public)
  elseif(f MATCHES "^apps/")
    set(own "apps")
  endif()
  if(own STREQUAL "")
    list(APPEND violations "${f}: outside every layer (src/<layer>/, include/absorber/<layer>/, apps/)")
    continue()
  endif()
  layer_rank("${own}" own_rank)
  if(own_rank LESS 0)
    list(APPEND violations "${f}: '${own}' is not a layer (${layers})")
    continue()
  endif()
  math(EXPR checked "${checked} + 1")
  file(STRINGS "${ROOT}/${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]absorber/|^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "#[ \t]*include[ \t]*[\"<]([^\">]+)[\">]")
      continue()
    endif()
    set(inc "${CMAKE_MATCH_1}")
    classify("${inc}" target inc_public)
    if(target STREQUAL "")
      continue()  # a header beside the file (apps/cli_common.hpp, tests): no layer to cross
    endif()
    layer_rank("${target}" target_rank)
    if(target_rank LESS 0)
      list(APPEND violations "${f}: includes \"${inc}\", which is in no layer")
      continue()
    endif()
    if(target_rank GREATER own_rank)
      list(APPEND violations "${f} (layer ${own}): includes \"${inc}\" of the higher layer ${target}")
    endif()
    if(public AND NOT inc_public)
      list(APPEND violations "${f} (public): includes the internal header \"${inc}\"")
    endif()
  endforeach()
endforeach()
list(LENGTH violations n)
if(n GREATER 0)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "check_layers: ${n} violation(s) of the layer rule in ${ROOT}:\n  ${text}")
endif()
if(checked EQUAL 0)
  message(FATAL_ERROR "check_layers: no source files under ${ROOT}")
endif()
message(STATUS "check_layers: ${checked} files, no include crosses a layer upwards")
