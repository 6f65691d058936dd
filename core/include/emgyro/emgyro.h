/* emgyro/emgyro.h: the whole public core API in one include. */
#ifndef EMGYRO_EMGYRO_H
#define EMGYRO_EMGYRO_H

#include "emgyro/export.h"

#include "emgyro/status.h"
#include "emgyro/rotation.h"
#include "emgyro/model.h"
#include "emgyro/torque.h"
#include "emgyro/apply.h"
#include "emgyro/motion.h"
#include "emgyro/rk4.h"
#include "emgyro/free_body.h"
#include "emgyro/dop853.h"
#include "emgyro/oracle.h"
#include "emgyro/averaged.h"
#include "emgyro/tolerance.h"
#include "emgyro/accurate.h"
#include "emgyro/body.h"
#include "emgyro/version.h"

/* Version of the linked library as "MAJOR.MINOR.PATCH"; a static string.
 * It equals EMGYRO_VERSION (emgyro/version.h) when the headers and the
 * library come from the same build. */
#ifdef __cplusplus
extern "C" {
#endif
EMG_API const char *emg_version(void);
#ifdef __cplusplus
}
#endif

#endif
