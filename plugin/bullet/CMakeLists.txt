# libemgyro_bullet: the thin C++ adapter that applies the core's torques to
# btRigidBody objects of a btDiscreteDynamicsWorld (optional; built when the
# top level finds pkg-config's bullet-float64 as PkgConfig::BULLET64).
# Arrows: plugin -> core.

# --- Refuse a Bullet whose headers and libraries disagree on precision. ----
# The core works in double; the adapter passes doubles straight into
# btScalar. A float Bullet, or double headers over float libraries, would
# either lose the digits the cross-validation needs or crash on the first
# call through a mismatched ABI. Check it here, at configure time.
if(NOT "${BULLET64_CFLAGS}" MATCHES "-DBT_USE_DOUBLE_PRECISION")
  message(FATAL_ERROR
    "emgyro: pkg-config bullet-float64 gives cflags '${BULLET64_CFLAGS}' without "
    "-DBT_USE_DOUBLE_PRECISION; the Bullet adapter needs Bullet's double-precision "
    "build. Install libbullet-dev (Debian ships bullet-float64) or configure with "
    "-DEMGYRO_WITH_BULLET=OFF.")
endif()

include(CheckCXXSourceCompiles)
include(CMakePushCheckState)
# Re-run at every configure (a cached answer would outlive a change of Bullet).
unset(EMGYRO_BULLET_PRECISION_MATCHES CACHE)
cmake_push_check_state(RESET)
set(CMAKE_REQUIRED_QUIET ON)
set(CMAKE_REQUIRED_LIBRARIES PkgConfig::BULLET64)
# 1. The headers, as the adapter compiles them, make btScalar a double.
# 2. The libraries export the double-precision symbols: every one of these
#    calls has btScalar in its mangled name (...Edd for double, ...Eff for
#    float), so the link fails when the libraries were built in float.
check_cxx_source_compiles([=[
#include <btBulletDynamicsCommon.h>
static_assert(sizeof(btScalar) == 8, "btScalar is not double: BT_USE_DOUBLE_PRECISION is not in effect");
int main() {
    btSphereShape shape(btScalar(0.5));
    btVector3 inertia(0, 0, 0);
    shape.calculateLocalInertia(btScalar(1), inertia);
    btRigidBody body(btScalar(1), nullptr, &shape, inertia);
    body.setDamping(btScalar(0), btScalar(0));
    body.setSleepingThresholds(btScalar(0), btScalar(0));
    return body.getInvMass() == btScalar(1) ? 0 : 1;
}
]=] EMGYRO_BULLET_PRECISION_MATCHES)
cmake_pop_check_state()
if(NOT EMGYRO_BULLET_PRECISION_MATCHES)
  message(FATAL_ERROR
    "emgyro: Bullet's headers and libraries disagree on precision (or do not link): "
    "a program compiled with '${BULLET64_CFLAGS}' (sizeof(btScalar) == 8) does not link "
    "against '${BULLET64_LINK_LIBRARIES}'. The Bullet adapter needs the double-precision "
    "libraries that match the headers (Debian: libbullet-dev, pkg-config bullet-float64). "
    "See CMakeFiles/CMakeError.log for the compiler output, or configure with "
    "-DEMGYRO_WITH_BULLET=OFF.")
endif()
message(STATUS "emgyro: Bullet ${BULLET64_VERSION} double precision found, the Bullet adapter is built")

emgyro_add_library(emgyro_bullet EXPORT_NAME bullet OUTPUT_NAME emgyro_bullet
  SOURCES src/bullet_set.cpp src/bullet_tick.cpp src/bullet_read.cpp src/bullet_build.cpp src/bullet_accurate.cpp src/bullet_accurate_check.cpp src/bullet_accurate_skip.cpp src/bullet_body.cpp
  HEADERS emgyro/bullet.h emgyro/bullet_body.h
  PC_NAME emgyro-bullet PC_DESCRIPTION "emgyro's Bullet adapter (C++17, Bullet double precision)"
  PC_REQUIRES emgyro bullet-float64)
set_target_properties(emgyro_bullet PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_features(emgyro_bullet PUBLIC cxx_std_17)
target_link_libraries(emgyro_bullet PUBLIC emgyro_core PkgConfig::BULLET64)
