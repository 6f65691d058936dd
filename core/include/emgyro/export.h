/* emgyro/export.h: EMG_API, the mark on every public function and object of
 * the emgyro libraries. The libraries are compiled with hidden default
 * visibility (CMake: C_VISIBILITY_PRESET hidden), so only what carries
 * EMG_API is exported from libemgyro.so, libemgyro_ode.so,
 * libemgyro_bullet.so and libemgyro_scenes.so; everything else stays
 * private to its library. Consumers need not define anything. */
#ifndef EMGYRO_EXPORT_H
#define EMGYRO_EXPORT_H

#if defined(_WIN32) || defined(__CYGWIN__)
/* Windows: the library build defines EMGYRO_BUILDING (CMake does it);
 * a static build defines EMGYRO_STATIC. */
#if defined(EMGYRO_STATIC)
#define EMG_API
#elif defined(EMGYRO_BUILDING)
#define EMG_API __declspec(dllexport)
#else
#define EMG_API __declspec(dllimport)
#endif
#elif defined(__GNUC__) || defined(__clang__)
#define EMG_API __attribute__((visibility("default")))
#else
#define EMG_API
#endif

#endif
