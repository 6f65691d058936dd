/* Engines "ode" and "ode-quick": placeholder until the ODE adapter lands (issue 5). */
