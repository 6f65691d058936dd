/* The command's own figures: the wall time of `emgyro` with no arguments
 * (the default job: paper-fig3 compared over 300 s with every engine, the
 * plot drawn) and of the same comparison without the plot, each the median
 * of a few runs in a scratch folder, with the CPU time of the default job
 * (user + system, gnuplot included) and one run's phase profile
 * (EMGYRO_PROFILE=1) in cli_profile.txt. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench.h"

#ifndef EMGYRO_BENCH_CLI_EXE
#define EMGYRO_BENCH_CLI_EXE ""
#endif

/* User + system time [s] of every child waited for so far (the command's
 * own children, gnuplot, included once it waited for them). */
static double children_cpu_s(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_CHILDREN, &ru) != 0) return 0.0;
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
        1e-6 * (double)ru.ru_stime.tv_usec;
}

/* Run the command with `args` (NULL-terminated, after argv[0]) in folder
 * `dir`, stdout to /dev/null, stderr to `err_path` (NULL: /dev/null),
 * EMGYRO_PROFILE set when `profile`. Returns 0 and sets *wall_s and *cpu_s
 * (the child's user + system time), or -1 (it failed or did not start). */
static int run_cli(const char *dir, const char *const *args, const char *err_path, int profile, double *wall_s,
                   double *cpu_s)
{
    const char *argv[16];
    int n = 0;
    argv[n++] = EMGYRO_BENCH_CLI_EXE;
    for (int i = 0; args[i] && n < 15; ++i) argv[n++] = args[i];
    argv[n] = NULL;
    fflush(NULL);
    double cpu0 = children_cpu_s();
    double t0 = bench_now_ns();
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int out = open("/dev/null", O_WRONLY);
        int err = err_path ? open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644) : open("/dev/null", O_WRONLY);
        if (out < 0 || err < 0 || chdir(dir) != 0) _exit(126);
        dup2(out, 1);
        dup2(err, 2);
        if (profile) setenv("EMGYRO_PROFILE", "1", 1);
        else unsetenv("EMGYRO_PROFILE");
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    *wall_s = (bench_now_ns() - t0) * 1e-9;
    *cpu_s = children_cpu_s() - cpu0;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* `reps` runs of one command: the median wall time under `key`, the median
 * CPU time under `cpu_key` (NULL: not kept). Returns 0 or 1. */
static int time_cli(bench_run *run, const char *dir, const char *const *args, int reps, const char *key,
                    const char *cpu_key)
{
    double wall[16], cpu[16];
    for (int r = 0; r < reps; ++r)
        if (run_cli(dir, args, NULL, 0, &wall[r], &cpu[r]) != 0) {
            fprintf(stderr, "emgyro_bench: cli: %s %s ... failed\n", EMGYRO_BENCH_CLI_EXE, args[0] ? args[0] : "");
            return 1;
        }
    bench_stats w = bench_stats_of(wall, reps), c = bench_stats_of(cpu, reps);
    bench_put_stats(run, key, w);
    if (cpu_key) bench_put_stats(run, cpu_key, c);
    printf("  %-26s %6.2f s wall (median of %d; %.2f to %.2f), %.2f s CPU\n", key, w.median, reps, w.min, w.max,
           c.median);
    return 0;
}

int bench_cli_run(bench_run *run)
{
    const bench_config *cfg = run->config;
    printf("\n# cli: the emgyro command (default job, and the same compare without the plot)\n");
    if (!EMGYRO_BENCH_CLI_EXE[0] || access(EMGYRO_BENCH_CLI_EXE, X_OK) != 0) {
        printf("  skipped: the emgyro command is not built (%s)\n", EMGYRO_BENCH_CLI_EXE);
        return 0;
    }
    char dir[] = "/tmp/emgyro-bench-cli-XXXXXX";
    if (!mkdtemp(dir)) {
        fprintf(stderr, "emgyro_bench: cli: cannot make a scratch folder: %s\n", strerror(errno));
        return 1;
    }
    char scene[4096], png[4200], profile[4200];
    snprintf(scene, sizeof scene, "%s/paper-fig3.json", cfg->scenes_dir);
    snprintf(png, sizeof png, "%s/p.png", dir);
    snprintf(profile, sizeof profile, "%s/cli_profile.txt", cfg->out_dir);
    int failed = 0;
    if (cfg->smoke) {
        /* the same commands over 1 s of the scene: that they run, not what they cost */
        const char *plot_args[] = {"compare", scene, "--t-end", "1", "--plot", png, "-q", NULL};
        const char *no_plot_args[] = {"compare", scene, "--t-end", "1", "-q", NULL};
        failed |= time_cli(run, dir, plot_args, 1, "cli.default_job_s", "cli.default_job_cpu_s");
        failed |= time_cli(run, dir, no_plot_args, 1, "cli.compare_no_plot_s", NULL);
    } else {
        const char *default_args[] = {"-q", NULL};
        const char *no_plot_args[] = {"compare", scene, "--t-end", "300", "-q", NULL};
        int reps = cfg->reps < 3 ? cfg->reps : 3;
        failed |= time_cli(run, dir, default_args, reps, "cli.default_job_s", "cli.default_job_cpu_s");
        failed |= time_cli(run, dir, no_plot_args, reps, "cli.compare_no_plot_s", NULL);
        /* one more default job for where its time goes */
        double w, c;
        if (!failed && run_cli(dir, default_args, profile, 1, &w, &c) == 0)
            printf("  phase profile of one default job (%.2f s): %s\n", w, profile);
    }
    const char *rm[] = {"emgyro-default.png", "emgyro-default.csv", "p.png", "p.csv"};
    for (size_t i = 0; i < sizeof rm / sizeof rm[0]; ++i) {
        char path[4300];
        snprintf(path, sizeof path, "%s/%s", dir, rm[i]);
        remove(path);
    }
    rmdir(dir);
    return failed;
}
