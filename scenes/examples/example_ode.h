/* example_ode.h: the ODE examples' (ode_tops.c, ode_accurate.c) contact generation, the part of an ordinary ODE
 * near callback that does not depend on the scene. Not installed. */
#ifndef EMGYRO_EXAMPLE_ODE_H
#define EMGYRO_EXAMPLE_ODE_H

#include <ode/ode.h>

#define EXAMPLE_ODE_MAX_CONTACTS 8 /* the most contact points example_ode_collide makes for one pair */

/* Collides geoms a and b (skipped when their bodies are joined) into at most max_contacts (<=
 * EXAMPLE_ODE_MAX_CONTACTS) contact joints in `contacts` of `world`, each with the surface *surface; returns the
 * number of contact points made. */
static inline int example_ode_collide(dWorldID world, dJointGroupID contacts, dGeomID a, dGeomID b, int max_contacts,
                                      const dSurfaceParameters *surface)
{
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (ba && bb && dAreConnected(ba, bb)) return 0;
    dContact c[EXAMPLE_ODE_MAX_CONTACTS];
    int n = dCollide(a, b, max_contacts, &c[0].geom, sizeof c[0]);
    for (int i = 0; i < n; ++i) {
        c[i].surface = *surface;
        dJointAttach(dJointCreateContact(world, contacts, &c[i]), ba, bb);
    }
    return n;
}

#endif
