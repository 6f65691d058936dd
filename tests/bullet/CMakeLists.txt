# Tests of the Bullet adapter (plugin/bullet) and the "bullet" engine.
# Without Bullet (no bullet-float64, or EMGYRO_WITH_BULLET=OFF) every test
# is still registered, as a stub that ctest reports as SKIPPED (not passed).
set(EMG_BULLET_TESTS bullet_accurate bullet_accurate_refusals bullet_accurate_scenes bullet_accurate_contact bullet_reliability bullet_free bullet_substeps bullet_torque bullet_crossval bullet_cap bullet_averaged bullet_engine bullet_api bullet_body bullet_body_energy bullet_body_refusals)

if(TARGET emgyro_bullet)
  foreach(name IN LISTS EMG_BULLET_TESTS)
    emgyro_add_test(${name} SOURCES test_${name}.cpp LIBS emgyro_bullet emgyro_scenes TIMEOUT 120 LABELS bullet)
    target_compile_definitions(${name} PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
    set_target_properties(${name} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  endforeach()
else()
  foreach(name IN LISTS EMG_BULLET_TESTS)
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: ${name} needs Bullet (pkg-config bullet-float64, EMGYRO_WITH_BULLET=ON)")
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: " LABELS bullet)
  endforeach()
endif()

# The Bullet example program (scenes/examples/bullet_tops.cpp), run and checked.
if(TARGET emgyro_bullet_tops)
  emgyro_add_test(bullet_example SOURCES test_bullet_example.cpp LIBS emgyro_bullet emgyro_scenes TIMEOUT 120 LABELS bullet)
  target_compile_definitions(bullet_example PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    EMG_BULLET_TOPS_EXE="$<TARGET_FILE:emgyro_bullet_tops>")
  set_target_properties(bullet_example PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  add_dependencies(bullet_example emgyro_bullet_tops)
endif()
