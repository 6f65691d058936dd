/* emgyro/tolerance.h: the tolerances the engine adapters' headers promise
 * (emgyro/ode.h, emgyro/bullet.h, emgyro/mujoco.h), defined once for every
 * adapter. */
#ifndef EMGYRO_TOLERANCE_H
#define EMGYRO_TOLERANCE_H

/* Relative tolerance of an engine body's mass, inertia and centre-of-mass
 * frame against the model's (1 - the body's value / the model's, or the
 * offset over the model's scale). */
#define EMG_MASS_REL_TOL 1e-9

/* Relative tolerance of an engine's gravity against the model's (0, 0, -g):
 * each component within EMG_GRAVITY_REL_TOL g. */
#define EMG_GRAVITY_REL_TOL 1e-12

/* How far a joint's anchor (and, for Bullet, the centre of mass) may be from
 * where the model puts it: EMG_POSITION_REL_TOL (1 + |x|) m, x the point's
 * own scale (|O| for the fixed point, |z_G| for the centre of mass). */
#define EMG_POSITION_REL_TOL 1e-9

/* Relative difference of the engine's and the free step's velocities at or
 * below which the accurate mode counts no contact load
 * (emg_accurate_contact_load): round-off of two runs of the same code. */
#define EMG_LOAD_ROUNDOFF 1e-12

#endif
