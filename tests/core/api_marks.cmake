# ctest script (core_api_marks): every function and object a public header
# declares (a line that starts with a return type and an emg_ name, or an
# `extern` emg_ object) carries EMG_API (emgyro/export.h). Without the mark
# the symbol is hidden in the shared library and programs fail to link.
# Arguments: -DPROJECT_DIR=...
file(GLOB headers ${PROJECT_DIR}/core/include/emgyro/*.h ${PROJECT_DIR}/plugin/*/include/emgyro/*.h
     ${PROJECT_DIR}/scenes/include/emgyro/*.h)
set(missing "")
set(marked 0)
foreach(h ${headers})
  file(STRINGS ${h} lines)
  foreach(line IN LISTS lines)
    if(line MATCHES "^EMG_API " OR line MATCHES "^extern EMG_API ")
      math(EXPR marked "${marked} + 1")
    elseif(line MATCHES "^(const |struct |unsigned )*[A-Za-z_][A-Za-z0-9_]*[ *]+emg_[A-Za-z0-9_]*\\("
           AND NOT line MATCHES "^(typedef|static|return) ")
      string(APPEND missing "\n  ${h}: ${line}")
    elseif(line MATCHES "^extern (const )?[A-Za-z_][A-Za-z0-9_]* +emg_")
      string(APPEND missing "\n  ${h}: ${line}")
    endif()
  endforeach()
endforeach()
if(missing)
  message(FATAL_ERROR "public declarations without EMG_API (put EMG_API in front; see emgyro/export.h):${missing}")
endif()
message(STATUS "${marked} public declarations, all marked EMG_API")
