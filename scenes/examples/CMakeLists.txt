# Example: adding emgyro to an existing ODE program (built and run by tests/ode).
add_executable(emgyro_ode_tops ode_tops.c)
target_link_libraries(emgyro_ode_tops PRIVATE emgyro_ode)
emgyro_warnings(emgyro_ode_tops)
