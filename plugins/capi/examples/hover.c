/* The engine from C: load the quadrotor, trim it in hover, step 10 s with a rotor-speed
 * step of +50 rpm on motor_1 at t = 1 s, print the final state.
 *
 *   cc -O2 -I plugins/capi/include plugins/capi/examples/hover.c \
 *      -L target/release -lvtol_capi -Wl,-rpath,$PWD/target/release -o target/hover
 *   target/hover aircraft/quadrotor.toml
 *
 * The same run from the command line, whose final row equals this output bit for bit:
 *   vtol simulate aircraft/quadrotor.toml --speed 0 --dt 0.004 --duration 10 \
 *        --step motor_1=50@1
 */
#include <stdio.h>
#include <stdlib.h>

#include "vtol.h"

/* Stops with the library's message when a call fails. */
static void check(VtolStatus status, const char *what) {
    if (status != VTOL_STATUS_OK) {
        fprintf(stderr, "%s failed (status %d): %s\n", what, (int)status, vtol_last_error());
        exit(1);
    }
}

int main(int argc, char **argv) {
    const char *path = argc > 1 ? argv[1] : "aircraft/quadrotor.toml";
    const double dt = 0.004, step_time = 1.0, duration = 10.0, delta_rpm = 50.0;

    VtolAircraft *aircraft = NULL;
    check(vtol_aircraft_load_file(path, NULL, 0, &aircraft), "loading the aircraft");
    size_t motor = 0, effectors = 0;
    check(vtol_aircraft_effector_index(aircraft, "motor_1", &motor), "finding motor_1");
    check(vtol_aircraft_effector_count(aircraft, &effectors), "counting the effectors");
    double delta = 0.0;
    check(vtol_aircraft_effector_to_si(aircraft, motor, delta_rpm, &delta), "converting rpm");

    VtolSimulation *sim = NULL;
    check(vtol_simulation_new(aircraft, dt, &sim), "making the simulation");
    vtol_aircraft_free(aircraft); /* the simulation keeps its own copy */
    VtolFlightCondition hover = vtol_flight_condition_level(0.0);
    check(vtol_simulation_trim(sim, &hover), "trimming in hover");

    double *commands = malloc(effectors * sizeof *commands);
    check(vtol_simulation_commands(sim, commands, effectors), "reading the trim commands");
    /* Zero-order hold: the commands of step k are those of its start time k dt. */
    const uint64_t before = (uint64_t)(step_time / dt + 0.5), total = (uint64_t)(duration / dt + 0.5);
    check(vtol_simulation_step(sim, before), "stepping to the rotor-speed step");
    commands[motor] += delta;
    check(vtol_simulation_set_commands(sim, commands, effectors), "setting the commands");
    check(vtol_simulation_step(sim, total - before), "stepping to the end");

    VtolRigidBody rb;
    check(vtol_simulation_rigid_body(sim, &rb), "reading the state");
    printf("time_s %.17g\n", rb.time_s);
    printf("position_ned_m %.17g %.17g %.17g\n", rb.position_ned_m[0], rb.position_ned_m[1], rb.position_ned_m[2]);
    printf("velocity_ned_m_s %.17g %.17g %.17g\n", rb.velocity_ned_m_s[0], rb.velocity_ned_m_s[1], rb.velocity_ned_m_s[2]);
    printf("quaternion %.17g %.17g %.17g %.17g\n", rb.quaternion[0], rb.quaternion[1], rb.quaternion[2], rb.quaternion[3]);
    printf("rates_body_rad_s %.17g %.17g %.17g\n", rb.rates_body_rad_s[0], rb.rates_body_rad_s[1], rb.rates_body_rad_s[2]);

    /* A refused call: a command array of the wrong length names what it needs. */
    if (vtol_simulation_set_commands(sim, commands, effectors + 1) != VTOL_STATUS_LENGTH) {
        fprintf(stderr, "a wrong length was not refused\n");
        return 1;
    }
    printf("refused: %s\n", vtol_last_error());

    free(commands);
    vtol_simulation_free(sim);
    return 0;
}
