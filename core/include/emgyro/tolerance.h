/* emgyro/tolerance.h: the tolerances the engine adapters' headers promise,
 * defined once for every adapter. */
#ifndef EMGYRO_TOLERANCE_H
#define EMGYRO_TOLERANCE_H

/* Relative difference of the engine's and the free step's velocities at or
 * below which the accurate mode counts no contact load
 * (emg_accurate_contact_load): round-off of two runs of the same code. */
#define EMG_LOAD_ROUNDOFF 1e-12

#endif
