/* emgyro oracle: invariants and exact nutation bounds and period per gyro,
 * from the initial state alone (no time stepping). */
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli.h"

static void oracle_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro oracle SCENE [--json]\n"
            "\n"
            "For every gyro of SCENE, from its initial state alone (docs/physics.md sections 4-5):\n"
            "the energy [J], the axial momentum C wz and the vertical momentum p_psi\n"
            "[kg m^2/s], and the exact nutation of the undamped motion: theta_min and\n"
            "theta_max [rad] from the roots of the quartic f(u), u = cos(theta), and the\n"
            "period [s] (from one theta_min to the next; 0 if theta is constant, as in a\n"
            "steady precession or a sleeping top: then small_nutation_period [s] gives\n"
            "the period of a small nutation about that state, and it is 0 otherwise). The\n"
            "nutation needs no damping, no perturbation and a vertical field and\n"
            "Newtonian direction; for other gyros it says why it is not available.\n"
            "Each quantity that is not a first integral of that gyro's motion says so and\n"
            "why: the energy with damping or an axial torque, C wz with axial damping or\n"
            "torque, p_psi (the momentum about the vertical) also with a field that is\n"
            "not vertical or a Newtonian centre off the Z axis.\n"
            "--json prints one JSON document with the same numbers (\"nutation\":\n"
            "{\"theta_min\", \"theta_max\", \"period\", \"theta_constant\" true or false,\n"
            "\"small_nutation_period\"}, and \"conserved\": {\"energy\", \"axial_momentum\",\n"
            "\"p_psi\"} true or false per gyro).\n");
}

/* What the oracle says of one gyro, from its initial state. */
typedef struct gyro_oracle {
    emg_invariants inv;
    emg_conservation cons;
    emg_status nutation_status; /* EMG_OK: nut is filled; else err says why */
    emg_nutation nut;
    emg_error err;
} gyro_oracle;

static void gyro_oracle_eval(const emg_scene_gyro *gy, gyro_oracle *out)
{
    emg_invariants_eval(&gy->model, &gy->state0, &out->inv);
    out->nutation_status = emg_nutation_eval(&gy->model, &gy->state0, &out->nut, &out->err);
    emg_conservation_eval(&gy->model, &out->cons);
}

/* Gyro g's entry of the --json document. */
static cJSON *gyro_oracle_json(int g, const gyro_oracle *r)
{
    cJSON *o = cJSON_CreateObject();
    cli_json_number(o, "gyro", g);
    cli_json_number(o, "energy", r->inv.energy);
    cli_json_number(o, "axial_momentum", r->inv.axial_momentum);
    cli_json_number(o, "p_psi", r->inv.p_psi);
    /* which of the three are first integrals of this gyro's motion */
    cJSON *cj = cJSON_AddObjectToObject(o, "conserved");
    cJSON_AddBoolToObject(cj, "energy", !r->cons.energy[0]);
    cJSON_AddBoolToObject(cj, "axial_momentum", !r->cons.axial_momentum[0]);
    cJSON_AddBoolToObject(cj, "p_psi", !r->cons.p_psi[0]);
    if (r->cons.p_psi[0]) cJSON_AddStringToObject(o, "p_psi_note", r->cons.p_psi);
    if (r->nutation_status == EMG_OK) {
        cJSON *n = cJSON_AddObjectToObject(o, "nutation");
        cli_json_number(n, "theta_min", r->nut.theta_min);
        cli_json_number(n, "theta_max", r->nut.theta_max);
        cli_json_number(n, "period", r->nut.period);
        cJSON_AddBoolToObject(n, "theta_constant", r->nut.period == 0.0);
        cli_json_number(n, "small_nutation_period", r->nut.small_nutation_period);
    } else {
        cJSON_AddNullToObject(o, "nutation");
        cJSON_AddStringToObject(o, "nutation_unavailable", r->err.message);
    }
    return o;
}

/* Gyro g's lines of the human output. */
static void gyro_oracle_print(int g, const gyro_oracle *r)
{
    const emg_conservation *c = &r->cons;
    printf("gyro %d:\n", g);
    printf("  energy          %.17g J%s%s\n", r->inv.energy, c->energy[0] ? "  " : "", c->energy);
    printf("  axial_momentum  %.17g kg m^2/s%s%s\n", r->inv.axial_momentum, c->axial_momentum[0] ? "  " : "",
           c->axial_momentum);
    printf("  p_psi           %.17g kg m^2/s%s%s\n", r->inv.p_psi, c->p_psi[0] ? "  " : "", c->p_psi);
    if (r->nutation_status != EMG_OK) {
        printf("  nutation        not available: %s\n", r->err.message);
        return;
    }
    printf("  theta_min       %.17g rad\n", r->nut.theta_min);
    printf("  theta_max       %.17g rad\n", r->nut.theta_max);
    if (r->nut.period == 0.0) {
        printf("  period          0 s (theta is constant)\n");
        printf("  small_nutation_period  %.17g s (of a small nutation about this steady state)\n",
               r->nut.small_nutation_period);
    } else {
        printf("  period          %.17g s\n", r->nut.period);
    }
}

/* Parse oracle's command line. Returns -1 (scene_path and json set: go
 * on), or the exit status: CLI_EXIT_OK after --help, CLI_EXIT_USAGE after
 * an error (said on stderr). */
static int oracle_parse(int argc, char **argv, const char **scene_path, int *json)
{
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            oracle_help(stdout);
            return CLI_EXIT_OK;
        } else if (strcmp(argv[i], "--json") == 0) {
            *json = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "emgyro oracle: unknown option \"%s\" (see emgyro oracle --help)\n", argv[i]);
            return CLI_EXIT_USAGE;
        } else if (!*scene_path) {
            *scene_path = cli_find_scene(argv[i]);
        } else {
            fprintf(stderr, "emgyro oracle: one scene only (got \"%s\" and \"%s\")\n", *scene_path, argv[i]);
            return CLI_EXIT_USAGE;
        }
    }
    if (!*scene_path) {
        fprintf(stderr, "emgyro oracle: no scene file given (usage: emgyro oracle SCENE [--json])\n");
        return CLI_EXIT_USAGE;
    }
    return -1;
}

int cli_cmd_oracle(int argc, char **argv)
{
    const char *scene_path = NULL;
    int json = 0;
    int parsed = oracle_parse(argc, argv, &scene_path, &json);
    if (parsed >= 0) return parsed;
    emg_scene scene;
    if (cli_load_scene(scene_path, &scene) != 0) return CLI_EXIT_USAGE;

    cJSON *root = json ? cJSON_CreateObject() : NULL;
    cJSON *gyros = NULL;
    if (json) {
        cJSON_AddStringToObject(root, "scene", scene.name);
        gyros = cJSON_AddArrayToObject(root, "gyros");
    } else {
        printf("scene %s: %d gyro%s (oracle from the initial state, no time stepping)\n", scene.name, scene.gyro_count,
               scene.gyro_count == 1 ? "" : "s");
    }
    for (int g = 0; g < scene.gyro_count; ++g) {
        gyro_oracle r;
        gyro_oracle_eval(&scene.gyros[g], &r);
        if (json) cJSON_AddItemToArray(gyros, gyro_oracle_json(g, &r));
        else gyro_oracle_print(g, &r);
    }
    int rc = CLI_EXIT_OK;
    if (json) {
        char *text = cJSON_Print(root);
        if (!text || printf("%s\n", text) < 0) rc = CLI_EXIT_FAILURE;
        cJSON_free(text);
        cJSON_Delete(root);
    }
    /* a failed write to stdout is reported (with its reason) by main's cli_streams_finish */
    emg_scene_free(&scene);
    return rc;
}
